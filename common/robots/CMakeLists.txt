# Robot models (PHANToM Premium 1.0, PHANToM Omni, 4B-SPM), joint friction, integrators, simulated plant.
add_library(teleop_robots
  robot_model.cpp
  model_registry.cpp
  phantom_premium.cpp
  phantom_omni.cpp
  friction.cpp
  simulated_robot.cpp
  spm4b.cpp
  spm4b_model.cpp
  simulated_device.cpp
)
target_include_directories(teleop_robots PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(teleop_robots PUBLIC teleop_core)
add_subdirectory(parallel)
