# Every test of this folder carries the labels `unit` and `launcher` (a directory property: ctest labels
# given through gtest_discover_tests PROPERTIES cannot hold a list).
set_property(DIRECTORY PROPERTY LABELS unit launcher)
# Unit tests of the launcher core (process supervision and run flow, with fake services) and of the
# real teleop_launch on bad input.
add_executable(launcher_test_child test_child.cpp)

add_executable(teleop_launcher_tests supervisor_test.cpp launcher_test.cpp run_session_test.cpp launch_cli_test.cpp
  dds_run_control_test.cpp)
target_link_libraries(teleop_launcher_tests PRIVATE teleop_launcher_core teleop_launcher_dds teleop_test_paths GTest::gtest_main)
add_dependencies(teleop_launcher_tests launcher_test_child teleop_launch)
gtest_discover_tests(teleop_launcher_tests DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60)
