# Message checks and conversions: used by the DDS-free service cores.
add_library(teleop_messages messages.cpp)
target_link_libraries(teleop_messages PUBLIC teleop_core teleop_idl)

# The periodic loop, the service lifecycle state machine and the stop signals: no DDS, so the
# launcher and the lifecycle's unit test link them without Cyclone.
teleop_find_package(Threads)
add_library(teleop_loop loop_stats.cpp periodic_loop.cpp signals.cpp lifecycle.cpp lockstep_schedule.cpp process_memory.cpp)
target_include_directories(teleop_loop PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(teleop_loop PUBLIC nlohmann_json::nlohmann_json PRIVATE teleop_runfolder)

# Logging and the shared service process (this part uses the DDS layer).
add_library(teleop_runtime csv_recorder.cpp probe_responder.cpp service_main.cpp lockstep_loop.cpp link_report.cpp
  ros2_mirror.cpp)
target_link_libraries(teleop_runtime
  PUBLIC teleop_loop teleop_core teleop_runfolder teleop_runfolder_scenario teleop_config teleop_robots teleop_dds teleop_messages teleop_ros2_idl
         nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE CLI11::CLI11)
