# Run analysis: reads a run folder's CSV and loop files and computes summary.json. No DDS.
add_library(teleop_analysis STATIC
  csv_table.cpp
  yaml_json.cpp
  run_analysis.cpp
)
target_include_directories(teleop_analysis PUBLIC ${PROJECT_SOURCE_DIR}/common)
# Only the scenario structs (header) are used, so the config library is not linked here.
target_link_libraries(teleop_analysis PUBLIC teleop_core nlohmann_json::nlohmann_json PRIVATE yaml-cpp)
