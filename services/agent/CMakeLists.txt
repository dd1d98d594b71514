# teleop_agent: the host agent of runs over several hosts (docs/hosts.md).
# The protocol (packets, file parts) and the core have no DDS; dds_agent_transport.cpp is its DDS
# side, which the launcher uses too.
add_library(teleop_agent_protocol STATIC agent_packet.cpp credentials.cpp)
target_include_directories(teleop_agent_protocol PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(teleop_agent_protocol PUBLIC teleop_core)
# The message types' hash: agents and launchers of other builds cannot exchange samples.
target_compile_definitions(teleop_agent_protocol PUBLIC TELEOP_IDL_SHA256="${TELEOP_IDL_SHA256}")

add_library(teleop_agent_dds STATIC dds_agent_transport.cpp)
target_link_libraries(teleop_agent_dds PUBLIC teleop_agent_protocol teleop_dds)

add_library(teleop_agent_core STATIC agent_core.cpp launcher_watchdog.cpp)
target_link_libraries(teleop_agent_core PUBLIC teleop_agent_protocol teleop_process teleop_runfolder_scenario nlohmann_json::nlohmann_json)

add_executable(teleop_agent main.cpp)
target_link_libraries(teleop_agent PRIVATE teleop_agent_core teleop_agent_dds teleop_config teleop_loop CLI11::CLI11)
