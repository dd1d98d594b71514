# Every test of this folder carries the labels `unit` and `interaction` (a directory property: ctest
# labels given through gtest_discover_tests PROPERTIES cannot hold a list).
set_property(DIRECTORY PROPERTY LABELS unit interaction)
# The interaction components (common/interaction): the wall, the hand, the bilateral ports and their
# registries, read through their entries' schemas and parsers as the loader reads them; their hot
# paths counted for allocations (alloc_counter.cpp replaces operator new in this binary); the
# passivity methods (TDPA, the wave transforms) on a 1-dof bench against the position-force baseline.
add_executable(teleop_interaction_tests interaction_registry_test.cpp wall_test.cpp hand_test.cpp
  bilateral_ports_test.cpp alloc_test.cpp tdpa_test.cpp passivity_test.cpp wave_variables_test.cpp
  two_port_tdpa_test.cpp wave_ports_test.cpp
  ${PROJECT_SOURCE_DIR}/tests/unit/common/alloc_counter.cpp)
target_link_libraries(teleop_interaction_tests PRIVATE teleop_interaction teleop_config_base teleop_robots
  GTest::gtest_main)
gtest_discover_tests(teleop_interaction_tests TEST_PREFIX "interaction." DISCOVERY_TIMEOUT 30)
