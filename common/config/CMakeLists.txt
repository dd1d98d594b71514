add_library(teleop_config scenario.cpp document_json.cpp schema.cpp schema_interval.cpp fields.cpp scenario_checks.cpp robots_section.cpp links_section.cpp
  reference_section.cpp control_law_section.cpp time_section.cpp hosts_section.cpp cyclone_config.cpp lockstep_graph.cpp predictor_section.cpp station_section.cpp plant_section.cpp
  controller_section.cpp delay_estimator_section.cpp)
# Validation uses the one registry of models (robots) and of QoS profiles (dds/qos_profiles.hpp).
target_link_libraries(teleop_config PUBLIC teleop_core teleop_dds_policies PRIVATE teleop_robots yaml-cpp)
target_link_libraries(teleop_config PRIVATE teleop_control)  # the law registry (control/law_registry.hpp)
# schema.hpp returns the scenario's JSON Schema as nlohmann::json (teleop_launch --schema).
target_link_libraries(teleop_config PUBLIC nlohmann_json::nlohmann_json)
