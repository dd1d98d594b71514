# The control-law registry and the built-in laws, each law file with its section parser, schema,
# builder and run-folder columns (law_registry.hpp). Above config's base and control, below the
# scenario loader (teleop_config), which reads every `control` section through the registry.
add_library(teleop_laws law_registry.cpp pd_gravity_law.cpp state_feedback_law.cpp computed_torque_law.cpp
  linearized_integral_law.cpp sliding_mode_law.cpp kinematic_coupling_law.cpp)
target_link_libraries(teleop_laws PUBLIC teleop_control teleop_config_base teleop_runfolder teleop_robots
  nlohmann_json::nlohmann_json)
