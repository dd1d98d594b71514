# Every test of this folder carries the labels `unit` and `predictor` (a directory property: ctest labels
# given through gtest_discover_tests PROPERTIES cannot hold a list).
set_property(DIRECTORY PROPERTY LABELS unit predictor)
# Krstic input-delay predictor: accuracy against a delayed simulated plant, closed loop, drift guard.
add_executable(teleop_predictor_tests predictor_accuracy_test.cpp predictor_closed_loop_test.cpp
                                      predictor_adaptation_test.cpp)
target_link_libraries(teleop_predictor_tests PRIVATE teleop_control teleop_robots GTest::gtest_main)
target_include_directories(teleop_predictor_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/common)
gtest_discover_tests(teleop_predictor_tests TEST_PREFIX "predictor." DISCOVERY_TIMEOUT 30)
