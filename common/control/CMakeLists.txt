# The control building blocks (laws' pieces, reference generators, task-to-joint mapping, the
# predictor). The scenario's types come from teleop_config_base; the laws and their registry are one
# floor up (laws/, teleop_laws), the scenario loader above them (teleop_config).
add_library(teleop_control reference.cpp joint_reference.cpp detail/reference_csv.cpp task_to_joint.cpp predictor.cpp plant_adaptation.cpp
  state_space.cpp model_linearization.cpp step_experiment.cpp state_feedback_design.cpp computed_torque.cpp)
# nlohmann_json: state_space.hpp returns nlohmann::json (to_json of a linear model).
target_link_libraries(teleop_control PUBLIC teleop_core teleop_config_base teleop_robots nlohmann_json::nlohmann_json)

# state_space.cpp is the costliest file (about 60 CPU-s): outside the unity batch it compiles beside
# the batches instead of making the control batch the build's tail (first command 185 -> 173 s, docs/building.md).
set_source_files_properties(state_space.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)

add_subdirectory(laws)
add_subdirectory(inputs)
