# The MCAP writer and reader and the recorder's core: files in the temp folder, no DDS.
add_executable(test_recording mcap_writer_test.cpp mcap_reader_test.cpp recorder_core_test.cpp)
target_include_directories(test_recording PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/common)
target_link_libraries(test_recording PRIVATE teleop_recording teleop_recorder_core GTest::gtest_main)
gtest_discover_tests(test_recording TEST_PREFIX "recording." DISCOVERY_TIMEOUT 30 PROPERTIES LABELS unit)
