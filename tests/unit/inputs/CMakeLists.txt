# Every test of this folder carries the labels `unit` and `inputs` (a directory property).
set_property(DIRECTORY PROPERTY LABELS unit inputs)
# The station-input registries with a lab's toy input (its own binary: the toy input would change the
# built-in lists other tests check).
add_executable(teleop_inputs_tests input_registry_test.cpp)
target_link_libraries(teleop_inputs_tests PRIVATE teleop_inputs teleop_config teleop_robots GTest::gtest_main)
target_include_directories(teleop_inputs_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/common
  ${PROJECT_SOURCE_DIR}/tests/unit/config)
gtest_discover_tests(teleop_inputs_tests TEST_PREFIX "inputs." DISCOVERY_TIMEOUT 30)
