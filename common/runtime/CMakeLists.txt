# Message checks and conversions: used by the DDS-free service cores.
add_library(teleop_messages messages.cpp)
target_link_libraries(teleop_messages PUBLIC teleop_core teleop_idl)

# Loops, logging and the shared service lifecycle (this part uses the DDS layer).
find_package(Threads REQUIRED)
add_library(teleop_runtime loop_stats.cpp periodic_loop.cpp csv_recorder.cpp probe_responder.cpp service_main.cpp)
target_link_libraries(teleop_runtime
  PUBLIC teleop_core teleop_runfolder teleop_config teleop_robots teleop_dds teleop_messages nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE CLI11::CLI11)
