# Benchmark programs (Google Benchmark, libbenchmark-dev).
find_package(benchmark REQUIRED)
add_executable(predictor_benchmark predictor_benchmark.cpp)
target_link_libraries(predictor_benchmark PRIVATE teleop_control teleop_robots benchmark::benchmark)
add_executable(estimator_benchmark estimator_benchmark.cpp)
target_link_libraries(estimator_benchmark PRIVATE teleop_delay_estimator_core teleop_runtime teleop_dds benchmark::benchmark)
add_executable(device_benchmark device_benchmark.cpp)
target_link_libraries(device_benchmark PRIVATE teleop_robots benchmark::benchmark)

# One DDS hop through common/dds, round trip, beside ddsperf's (benchmarks/hop_latency drives both).
add_executable(hop_benchmark hop_benchmark.cpp)
target_link_libraries(hop_benchmark PRIVATE teleop_messages teleop_dds)
# Smoke test of the driver: --quick over loopback (no root), checks the JSON's shape, never a latency.
if(TELEOP_BUILD_TESTS)
  add_test(NAME bench.HopLatencyQuick COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/hop_latency_test.py)
  set_tests_properties(bench.HopLatencyQuick PROPERTIES
    ENVIRONMENT HOP_BENCHMARK_BIN=$<TARGET_FILE_DIR:hop_benchmark>
    LABELS bench
    TIMEOUT 180)
endif()
