# Every test of this folder carries the labels `unit` and `config` (a directory property: ctest labels
# given through gtest_discover_tests PROPERTIES cannot hold a list).
set_property(DIRECTORY PROPERTY LABELS unit config)
# Scenario loader: every bad input of docs/scenario.md names file, field and value; the seed file loads.
# The scenario schema: the reader, docs/scenario.md and the JSON Schema against it.
add_executable(teleop_config_tests scenario_test.cpp latency_config_test.cpp delay_config_test.cpp
  joint_station_config_test.cpp
  control_law_config_test.cpp qos_config_test.cpp linearized_integral_config_test.cpp
  schema_test.cpp schema_docs_test.cpp time_config_test.cpp hosts_config_test.cpp loader_hardening_test.cpp
  fault_config_test.cpp realtime_config_test.cpp ranges_test.cpp document_test.cpp channel_config_test.cpp
  seed003_config_test.cpp)
target_link_libraries(teleop_config_tests PRIVATE teleop_config teleop_laws teleop_inputs teleop_control teleop_robots yaml-cpp
  teleop_test_paths GTest::gtest_main)
target_include_directories(teleop_config_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/common)
# The shipped scenarios are read (never written) from the source tree.
gtest_discover_tests(teleop_config_tests TEST_PREFIX "config." DISCOVERY_TIMEOUT 30)
