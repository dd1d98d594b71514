# Every test of this folder carries the labels `unit` and `analysis` (a directory property: ctest labels
# given through gtest_discover_tests PROPERTIES cannot hold a list).
set_property(DIRECTORY PROPERTY LABELS unit analysis)
# Unit tests of the run analysis on synthetic run folders written by the tests.
add_executable(teleop_analysis_tests analysis_test.cpp step_response_test.cpp tick_latency_test.cpp non_finite_test.cpp
  golden_test.cpp analyser_test.cpp)
target_link_libraries(teleop_analysis_tests PRIVATE teleop_analysis teleop_runfolder teleop_config teleop_test_paths GTest::gtest_main)
# golden_test.cpp reads the committed fixture run folders and golden files.
gtest_discover_tests(teleop_analysis_tests DISCOVERY_TIMEOUT 30)
