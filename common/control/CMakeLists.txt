add_library(teleop_control reference.cpp joint_reference.cpp detail/reference_csv.cpp task_to_joint.cpp predictor.cpp
  state_space.cpp model_linearization.cpp step_experiment.cpp state_feedback_design.cpp computed_torque.cpp
  law_registry.cpp laws/pd_gravity_law.cpp laws/state_feedback_law.cpp laws/computed_torque_law.cpp
  laws/linearized_integral_law.cpp)
# nlohmann_json: state_space.hpp returns nlohmann::json (to_json of a linear model).
target_link_libraries(teleop_control PUBLIC teleop_core teleop_config teleop_robots nlohmann_json::nlohmann_json)
# The laws read their own config sections with config/fields.hpp (yaml-cpp); config in turn asks the
# law registry for the laws' names and sections (a cycle of two static libraries, which CMake links).
target_link_libraries(teleop_control PRIVATE yaml-cpp)

# state_space.cpp is the costliest file (about 60 CPU-s): outside the unity batch it compiles beside
# the batches instead of making the control batch the build's tail (first command 185 -> 173 s, docs/building.md).
set_source_files_properties(state_space.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
