# Benchmark programs (Google Benchmark, libbenchmark-dev).
find_package(benchmark REQUIRED)
add_executable(predictor_benchmark predictor_benchmark.cpp)
target_link_libraries(predictor_benchmark PRIVATE teleop_control teleop_robots benchmark::benchmark nlohmann_json::nlohmann_json)
add_executable(estimator_benchmark estimator_benchmark.cpp)
target_link_libraries(estimator_benchmark PRIVATE teleop_delay_estimator_core teleop_runtime teleop_dds benchmark::benchmark)
add_executable(device_benchmark device_benchmark.cpp)
target_link_libraries(device_benchmark PRIVATE teleop_robots benchmark::benchmark nlohmann_json::nlohmann_json)

# One DDS hop through common/dds, round trip, beside ddsperf's (benchmarks/hop_latency drives both).
# hop_probe_types.idl: diagnostic twins of JointState (unkeyed, integer key) for hop_benchmark --type,
# compiled once into a C library as idl/CMakeLists.txt does with teleop.idl.
idlc_generate(TARGET hop_probe_types_gen FILES ${CMAKE_CURRENT_SOURCE_DIR}/hop_probe_types.idl WARNINGS no-implicit-extensibility)
add_library(hop_probe_types STATIC ${CMAKE_CURRENT_BINARY_DIR}/hop_probe_types.c)
target_include_directories(hop_probe_types PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(hop_probe_types PUBLIC CycloneDDS::ddsc)
add_executable(hop_benchmark hop_benchmark.cpp)
target_link_libraries(hop_benchmark PRIVATE teleop_messages teleop_dds hop_probe_types)

# Smoke tests (label `bench`) of each tool's --quick --json contract (deploy/bench): the JSON has its
# documented keys and finite positive figures; their size is never asserted.
if(TELEOP_BUILD_TESTS)
  # The hop driver: --quick over loopback (no root).
  add_test(NAME bench.HopLatencyQuick COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/hop_latency_test.py)
  set_tests_properties(bench.HopLatencyQuick PROPERTIES
    ENVIRONMENT HOP_BENCHMARK_BIN=$<TARGET_FILE_DIR:hop_benchmark>
    LABELS bench
    TIMEOUT 180)
  find_package(Python3 COMPONENTS Interpreter)
  if(Python3_Interpreter_FOUND)
    foreach(bench predictor device)
      set(json "${CMAKE_CURRENT_BINARY_DIR}/${bench}_quick.json")
      add_test(NAME Bench.${bench}_quick_json
               COMMAND ${CMAKE_COMMAND} -E env
                       sh -c "\"$<TARGET_FILE:${bench}_benchmark>\" --quick --json \"${json}\" > /dev/null && \"${Python3_EXECUTABLE}\" \"${CMAKE_CURRENT_SOURCE_DIR}/check_bench_json.py\" ${bench} \"${json}\"")
      set_tests_properties(Bench.${bench}_quick_json PROPERTIES LABELS bench TIMEOUT 120)
    endforeach()
  endif()
endif()
