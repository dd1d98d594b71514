add_library(teleop_control reference.cpp joint_reference.cpp detail/reference_csv.cpp task_to_joint.cpp predictor.cpp
  state_space.cpp model_linearization.cpp step_experiment.cpp state_feedback_design.cpp computed_torque.cpp)
# nlohmann_json: state_space.hpp returns nlohmann::json (to_json of a linear model).
target_link_libraries(teleop_control PUBLIC teleop_core teleop_config teleop_robots nlohmann_json::nlohmann_json)
