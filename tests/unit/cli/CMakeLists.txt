# Every test of this folder carries the labels `unit` and `cli`.
set_property(DIRECTORY PROPERTY LABELS unit cli)
# teleop's DDS-free parts (services/cli): the hz/delay windows and the run lookup.
add_executable(teleop_cli_tests topic_stats_test.cpp)
target_link_libraries(teleop_cli_tests PRIVATE teleop_cli_core GTest::gtest_main)
target_include_directories(teleop_cli_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/common)
gtest_discover_tests(teleop_cli_tests TEST_PREFIX "cli." DISCOVERY_TIMEOUT 30)
