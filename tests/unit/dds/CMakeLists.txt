# Every test of this folder carries the labels `unit` and `dds` (a directory property: ctest labels
# given through gtest_discover_tests PROPERTIES cannot hold a list).
set_property(DIRECTORY PROPERTY LABELS unit dds)
# Unit tests of the DDS layer: real Cyclone DDS, in-process and one child process, loopback only.
add_executable(test_dds test_dds.cpp qos_profiles_test.cpp round_trip_test.cpp reader_test.cpp matching_test.cpp
  entities_test.cpp link_impairment_dds_test.cpp writer_filter_dds_test.cpp data_signal_test.cpp ${PROJECT_SOURCE_DIR}/tests/unit/common/alloc_counter.cpp)
target_link_libraries(test_dds PRIVATE teleop_dds GTest::gtest)
target_include_directories(test_dds PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/common)
# The tests set CYCLONEDDS_URI themselves (to deploy/cyclonedds/loopback.xml) unless it is set.
gtest_discover_tests(test_dds DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60)

# LinkImpairment / DelayLine core: fake clock, deterministic, no DDS traffic.
add_executable(test_link_impairment link_impairment_test.cpp writer_filter_test.cpp)
target_link_libraries(test_link_impairment PRIVATE teleop_dds GTest::gtest_main)
gtest_discover_tests(test_link_impairment TEST_PREFIX "dds_core." DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60)

# QoS profiles, overrides and the matching rule (qos_rule_test.cpp: no DDS traffic), and the same
# rule and every applied policy checked against Cyclone in-process (qos_dds_test.cpp, own main: it
# sets the loopback configuration).
add_executable(test_qos qos_rule_test.cpp qos_dds_test.cpp)
target_link_libraries(test_qos PRIVATE teleop_dds teleop_test_paths GTest::gtest)
target_include_directories(test_qos PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/common)
# The profiles table of docs/topics.md is checked against the registry (the docs cannot drift).
gtest_discover_tests(test_qos TEST_PREFIX "dds_qos." DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 120)

# The topic-type table generated from the IDL (no DDS traffic).
add_executable(test_topic_types topic_types_test.cpp)
target_link_libraries(test_topic_types PRIVATE teleop_dds_types teleop_dds teleop_test_paths GTest::gtest_main)
gtest_discover_tests(test_topic_types TEST_PREFIX "dds_types." DISCOVERY_TIMEOUT 30)

# Serialized samples decoded and republished (dds/serialized_sample.hpp): real Cyclone in-process.
add_executable(test_dds_raw serialized_sample_test.cpp)
target_link_libraries(test_dds_raw PRIVATE teleop_dds_raw GTest::gtest)
target_include_directories(test_dds_raw PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/common)
gtest_discover_tests(test_dds_raw TEST_PREFIX "dds_raw." DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60)
