# Run analysis: reads a run folder's CSV and loop files and computes summary.json. No DDS.
add_library(teleop_analysis STATIC
  csv_table.cpp
  yaml_json.cpp
  run_analysis.cpp
  foreign_writers.cpp
  step_response.cpp
  tick_latency.cpp
  non_finite.cpp
)
target_include_directories(teleop_analysis PUBLIC ${PROJECT_SOURCE_DIR}/common)
# teleop_control for step_metrics (seed 000 step responses); teleop_config for the loaded scenario
# (its accessors: Scenario::service, ServiceConfig::controller, ...).
target_link_libraries(teleop_analysis PUBLIC teleop_core teleop_control teleop_config nlohmann_json::nlohmann_json
  PRIVATE teleop_runfolder yaml-cpp)
