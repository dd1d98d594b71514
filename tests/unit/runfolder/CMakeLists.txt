# Every test of this folder carries the labels `unit` and `runfolder` (a directory property: ctest labels
# given through gtest_discover_tests PROPERTIES cannot hold a list).
set_property(DIRECTORY PROPERTY LABELS unit runfolder)
# The run-folder schema, docs/summary.md against it, and a committed run folder against it.
add_executable(teleop_runfolder_tests schema_test.cpp atomic_file_test.cpp)
# The laws' own columns come from the law registry (teleop_laws).
target_link_libraries(teleop_runfolder_tests PRIVATE teleop_runfolder teleop_laws nlohmann_json::nlohmann_json teleop_test_paths GTest::gtest_main)
gtest_discover_tests(teleop_runfolder_tests TEST_PREFIX "runfolder." DISCOVERY_TIMEOUT 30)

# The run's disk budget against the scenarios and the fixture run folders.
add_executable(teleop_disk_budget_tests disk_budget_test.cpp)
target_link_libraries(teleop_disk_budget_tests PRIVATE teleop_runfolder_scenario teleop_test_paths GTest::gtest_main)
target_include_directories(teleop_disk_budget_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/common)
gtest_discover_tests(teleop_disk_budget_tests TEST_PREFIX "runfolder." DISCOVERY_TIMEOUT 30)
