# Every test of this folder carries the labels `unit` and `robots` (a directory property: ctest labels
# given through gtest_discover_tests PROPERTIES cannot hold a list).
set_property(DIRECTORY PROPERTY LABELS unit robots)
add_executable(teleop_robots_tests
  model_identities_test.cpp
  robot_model_test.cpp
  phantom_premium_test.cpp
  phantom_omni_test.cpp
  simulation_test.cpp
  tip_load_test.cpp
  spm4b_test.cpp
  spm4b_model_test.cpp
  spm4b_step_test.cpp
  virtual_chain_test.cpp
)
target_link_libraries(teleop_robots_tests PRIVATE teleop_robots GTest::gtest_main)
gtest_discover_tests(teleop_robots_tests TEST_PREFIX "robots." DISCOVERY_TIMEOUT 60)

# The model and device registries, as a lab's component uses them: its own executable, since
# registering changes the process's registries that the tests above list.
add_executable(teleop_robots_registry_tests model_registry_test.cpp)
target_link_libraries(teleop_robots_registry_tests PRIVATE teleop_robots GTest::gtest_main)
gtest_discover_tests(teleop_robots_registry_tests TEST_PREFIX "robots." DISCOVERY_TIMEOUT 60)

# Replaces global operator new to count allocations: kept in its own executable.
add_executable(teleop_robots_alloc_test alloc_test.cpp)
target_link_libraries(teleop_robots_alloc_test PRIVATE teleop_robots GTest::gtest_main)
gtest_discover_tests(teleop_robots_alloc_test TEST_PREFIX "robots." DISCOVERY_TIMEOUT 60)
