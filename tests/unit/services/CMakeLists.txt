# Every test of this folder carries the labels `unit` and `services` (a directory property: ctest labels
# given through gtest_discover_tests PROPERTIES cannot hold a list).
set_property(DIRECTORY PROPERTY LABELS unit services)
# DDS-free service cores: plant, controller, station (task and joint space).
add_executable(teleop_services_tests plant_core_test.cpp controller_core_test.cpp station_core_test.cpp
  joint_setpoint_core_test.cpp operator_station_core_test.cpp recorded_master_test.cpp ${PROJECT_SOURCE_DIR}/tests/unit/common/alloc_counter.cpp)
target_link_libraries(teleop_services_tests PRIVATE
  teleop_plant_core teleop_controller_core teleop_station_core teleop_messages teleop_control teleop_laws teleop_config
  teleop_recording teleop_dds_types teleop_test_paths GTest::gtest_main)
target_include_directories(teleop_services_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/common)
# The station test runs the shipped seed scenario, read (never written) from the source tree.
gtest_discover_tests(teleop_services_tests TEST_PREFIX "services." DISCOVERY_TIMEOUT 30)
