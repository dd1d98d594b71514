# Every test of this folder carries the labels `unit` and `delay_estimator` (a directory property: ctest labels
# given through gtest_discover_tests PROPERTIES cannot hold a list).
set_property(DIRECTORY PROPERTY LABELS unit delay_estimator)
# Delay estimator core: NTP exchange arithmetic, min-delay clock filter, windowed statistics, losses.
add_executable(teleop_delay_estimator_tests exchange_test.cpp statistics_test.cpp bookkeeping_test.cpp
  estimator_settings_test.cpp ${PROJECT_SOURCE_DIR}/tests/unit/common/alloc_counter.cpp)
target_link_libraries(teleop_delay_estimator_tests PRIVATE teleop_delay_estimator_core GTest::gtest_main)
gtest_discover_tests(teleop_delay_estimator_tests TEST_PREFIX "delay_estimator." DISCOVERY_TIMEOUT 30)
