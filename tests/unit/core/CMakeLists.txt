# Every test of this folder carries the labels `unit` and `core` (a directory property: ctest labels
# given through gtest_discover_tests PROPERTIES cannot hold a list).
set_property(DIRECTORY PROPERTY LABELS unit core)
add_executable(teleop_core_tests registry_test.cpp)
target_link_libraries(teleop_core_tests PRIVATE teleop_core GTest::gtest_main)
gtest_discover_tests(teleop_core_tests TEST_PREFIX "core." DISCOVERY_TIMEOUT 30)
