# Every test of this folder carries the labels `unit` and `services` (a directory property: ctest labels
# given through gtest_discover_tests PROPERTIES cannot hold a list).
set_property(DIRECTORY PROPERTY LABELS unit services)
# Not in a sanitizer build: malloc_counter.cpp forwards malloc to glibc's __libc_malloc, so ASan
# would be handed memory it never allocated (the executable crashes at once; deploy/sanitize).
if(TELEOP_SANITIZE)
  return()
endif()
# The real service nodes (teleop_*_node libraries) over in-process Cyclone DDS: their ticks and the
# probe responder's reply path do not allocate. Replaces operator new: its own executable.
add_executable(teleop_node_alloc_tests node_alloc_test.cpp malloc_counter.cpp
  ${PROJECT_SOURCE_DIR}/tests/unit/common/alloc_counter.cpp)
target_link_libraries(teleop_node_alloc_tests PRIVATE
  teleop_plant_node teleop_controller_node teleop_station_node teleop_delay_estimator_node teleop_test_paths GTest::gtest_main)
target_include_directories(teleop_node_alloc_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/common)
# The shipped scenarios are read (never written) from the source tree.
gtest_discover_tests(teleop_node_alloc_tests TEST_PREFIX "nodes." DISCOVERY_TIMEOUT 30
  PROPERTIES TIMEOUT 120)
