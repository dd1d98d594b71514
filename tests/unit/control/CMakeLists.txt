# Every test of this folder carries the labels `unit` and `control` (a directory property: ctest labels
# given through gtest_discover_tests PROPERTIES cannot hold a list).
set_property(DIRECTORY PROPERTY LABELS unit control)
# Control: reference generators (task and joint space), PD+G, task-to-joint mapping, state-space design.
add_executable(teleop_control_tests control_test.cpp joint_reference_test.cpp linearize_test.cpp pole_sets_test.cpp
  pole_placement_test.cpp discrete_state_feedback_test.cpp model_linearization_test.cpp step_experiment_test.cpp state_feedback_design_test.cpp
  ${PROJECT_SOURCE_DIR}/tests/unit/common/alloc_counter.cpp)
target_link_libraries(teleop_control_tests PRIVATE teleop_control teleop_test_paths GTest::gtest_main)
target_include_directories(teleop_control_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/common)
# The linearisation test also runs the teleop_linearize command once.
add_dependencies(teleop_control_tests teleop_linearize)
gtest_discover_tests(teleop_control_tests TEST_PREFIX "control." DISCOVERY_TIMEOUT 30)
