# Integration tests: the real service executables, started as separate processes, talking over
# real DDS (loopback). Each run uses its own DDS domain and partition, so they cannot disturb each
# other, but they are timing-sensitive and share two cores: run them one at a time.
add_executable(teleop_integration_tests
  process.cpp
  seed002_test.cpp
  plant_bad_input_test.cpp
  delay_test.cpp
  joint_station_test.cpp
  seed000_test.cpp
  seed002_appA_test.cpp
  lockstep_test.cpp
  hosts_test.cpp
)
target_link_libraries(teleop_integration_tests PRIVATE teleop_dds teleop_runtime teleop_runfolder teleop_analysis
  nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(teleop_integration_tests PRIVATE
  TELEOP_BIN_DIR="${PROJECT_BINARY_DIR}/bin"
  TELEOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(teleop_integration_tests
  DISCOVERY_TIMEOUT 30
  PROPERTIES RUN_SERIAL TRUE LABELS integration TIMEOUT 300)
