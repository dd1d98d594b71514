# The station inputs (reference generators) as registries, each built-in input with its section's
# schema, parser and builder (input_registry.hpp). Beside the laws: above config's base and control,
# below the scenario loader (teleop_config), which reads every `reference` section through them.
add_library(teleop_inputs input_registry.cpp task_inputs.cpp joint_inputs.cpp tip_path_inputs.cpp)
target_link_libraries(teleop_inputs PUBLIC teleop_control teleop_config_base teleop_robots)
