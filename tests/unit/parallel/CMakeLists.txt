# Every test of this folder carries the labels `unit` and `parallel` (a directory property).
set_property(DIRECTORY PROPERTY LABELS unit parallel)
# Seed 003's mechanisms (common/robots/parallel): A(q) S(q) = 0, S against finite differences of the
# loop-closure equations, the virtual chain's platform velocity against the mechanism's.
add_executable(teleop_parallel_tests three_rrr_test.cpp delta4_test.cpp)
target_link_libraries(teleop_parallel_tests PRIVATE teleop_parallel GTest::gtest_main)
gtest_discover_tests(teleop_parallel_tests TEST_PREFIX "parallel." DISCOVERY_TIMEOUT 30)
