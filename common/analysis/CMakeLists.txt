# Run analysis: reads a run folder's CSV and loop files and computes summary.json, one analyser per
# group of figures (analyser.hpp). No DDS, no YAML (the scenario comes typed from teleop_config).
add_library(teleop_analysis
  csv_table.cpp
  run_analysis.cpp
  analyser.cpp
  log_extent.cpp
  tracking.cpp
  delay.cpp
  response_analysers.cpp
  host_load.cpp
  loop_analysers.cpp
  foreign_writers.cpp
  step_response.cpp
  tick_latency.cpp
  non_finite.cpp
  bilateral.cpp
  mechanism.cpp
)
target_include_directories(teleop_analysis PUBLIC ${PROJECT_SOURCE_DIR}/common)
# teleop_control for step_metrics (seed 000 step responses); teleop_inputs for a joint step's settings; teleop_config for the loaded scenario
# (its accessors: Scenario::service, ServiceConfig::controller, ...). teleop_runfolder is public:
# analyser.hpp's entries declare their keys with runfolder::SummaryKeySpec.
target_link_libraries(teleop_analysis PUBLIC teleop_core teleop_control teleop_inputs teleop_config teleop_runfolder
  nlohmann_json::nlohmann_json)
