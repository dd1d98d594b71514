# Core (no DDS) as a library so unit tests link it directly; the node adds the DDS side.
add_library(teleop_recorder_core recorder_core.cpp)
target_include_directories(teleop_recorder_core PUBLIC ${PROJECT_SOURCE_DIR}/services)
target_link_libraries(teleop_recorder_core PUBLIC teleop_recording nlohmann_json::nlohmann_json)

add_executable(teleop_record main.cpp recorder_node.cpp)
target_link_libraries(teleop_record PRIVATE teleop_recorder_core teleop_dds_raw teleop_loop CLI11::CLI11)
