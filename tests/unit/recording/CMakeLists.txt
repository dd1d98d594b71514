# The MCAP writer and the recorder's core: files in the temp folder, no DDS.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD_TEST REQUIRED IMPORTED_TARGET libzstd)
add_executable(test_recording mcap_writer_test.cpp recorder_core_test.cpp)
target_link_libraries(test_recording PRIVATE teleop_recording teleop_recorder_core PkgConfig::ZSTD_TEST GTest::gtest_main)
gtest_discover_tests(test_recording TEST_PREFIX "recording." DISCOVERY_TIMEOUT 30 PROPERTIES LABELS unit)
