# Every test of this folder carries the labels `unit` and `runtime` (a directory property: ctest labels
# given through gtest_discover_tests PROPERTIES cannot hold a list).
set_property(DIRECTORY PROPERTY LABELS unit runtime)
# Runtime: message checks, loop statistics and periodic loop, CSV recorder.
add_executable(teleop_runtime_tests messages_test.cpp loop_stats_test.cpp csv_recorder_test.cpp)
target_link_libraries(teleop_runtime_tests PRIVATE teleop_runtime teleop_messages GTest::gtest_main)
target_include_directories(teleop_runtime_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/common)
gtest_discover_tests(teleop_runtime_tests TEST_PREFIX "runtime." DISCOVERY_TIMEOUT 30)

# The service lifecycle state machine, the stop signals with a fake node, the lockstep schedule and the
# inputs' stale watch, the process memory helpers: no DDS linked.
add_executable(teleop_lifecycle_tests lifecycle_test.cpp lockstep_schedule_test.cpp stale_watch_test.cpp process_memory_test.cpp)
target_link_libraries(teleop_lifecycle_tests PRIVATE teleop_loop GTest::gtest_main)
gtest_discover_tests(teleop_lifecycle_tests TEST_PREFIX "runtime." DISCOVERY_TIMEOUT 30)
