# Unit tests of the DDS layer: real Cyclone DDS, in-process and one child process, loopback only.
add_executable(test_dds test_dds.cpp alloc_counter.cpp)
target_link_libraries(test_dds PRIVATE teleop_dds GTest::gtest)
# The tests set CYCLONEDDS_URI themselves (to deploy/cyclonedds/loopback.xml) unless it is set.
gtest_discover_tests(test_dds DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60 LABELS dds)
