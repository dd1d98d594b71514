# The interaction components as registries (interaction_registry.hpp): environments (what a plant's
# slave touches), operator models (who holds a station's master) and bilateral architectures (the
# master's half of the feedback), each built-in with its section's schema, parser and builder. Beside
# the laws and the station inputs: above robots and config's base, below the scenario loader
# (teleop_config), which reads those sections through them. DDS-free.
add_library(teleop_interaction interaction_registry.cpp wall.cpp free_space.cpp hand.cpp bilateral_ports.cpp tdpa.cpp
  two_port_tdpa.cpp wave_ports.cpp
  wave_variables.cpp)
# nlohmann_json: each component reports its parameters into loop.json (report(nlohmann::json&)).
target_link_libraries(teleop_interaction PUBLIC teleop_robots teleop_config_base teleop_core
  nlohmann_json::nlohmann_json)
