add_library(teleop_station_core station_core.cpp joint_setpoint_core.cpp operator_station_core.cpp station_setup.cpp
  recorded_master.cpp)
target_include_directories(teleop_station_core PUBLIC ${PROJECT_SOURCE_DIR}/services)
target_link_libraries(teleop_station_core PUBLIC teleop_robots teleop_control teleop_laws teleop_inputs teleop_interaction teleop_config teleop_messages
  PRIVATE teleop_recording teleop_dds_types)

# The DDS nodes (task space, with an operator, joint space) as a library, so the allocation tests can tick them.
add_library(teleop_station_node station_node.cpp joint_station_node.cpp operator_station_node.cpp)
target_link_libraries(teleop_station_node PUBLIC teleop_station_core teleop_runtime)

add_executable(teleop_station main.cpp)
target_link_libraries(teleop_station PRIVATE teleop_station_node)
