# Robot models (PHANToM Premium 1.0, PHANToM Omni, 4B-SPM, seed 003's mechanisms on their virtual
# chains), joint friction, integrators, simulated plant.
add_library(teleop_robots
  robot_model.cpp
  model_registry.cpp
  phantom_premium.cpp
  phantom_omni.cpp
  friction.cpp
  simulated_robot.cpp
  spm4b.cpp
  spm4b_simulator.cpp
  spm4b_model.cpp
  simulated_device.cpp
  virtual_chain_models.cpp
  virtual_chain_devices.cpp
)
target_include_directories(teleop_robots PUBLIC ${PROJECT_SOURCE_DIR}/common)
# teleop_parallel (kinematics only) depends on teleop_core alone: no cycle.
target_link_libraries(teleop_robots PUBLIC teleop_core teleop_parallel)
add_subdirectory(parallel)
