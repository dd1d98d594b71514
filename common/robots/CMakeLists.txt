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
  spm4b_dynamics.cpp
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
# The 4B-SPM step (docs/models.md, "Cost"): -O3 for the unrolling and vectorisation of its 3 x 3
# blocks, and no semantic interposition so the library's own exported helpers inline into the step
# (-fPIC alone makes every call to an exported function a PLT call that cannot be inlined).
# EIGEN_UNALIGNED_VECTORIZE=0: Eigen otherwise loads two doubles of a Vector3d at once right after
# they were stored one by one, and that load waits for store forwarding (perf: ~1/4 of the step);
# it changes only the code of unaligned fixed-size objects, not any type's size or alignment.
# Source properties take these files out of the unity batch (CMake's UNITY_BUILD).
set_source_files_properties(spm4b.cpp spm4b_dynamics.cpp spm4b_simulator.cpp PROPERTIES
  COMPILE_OPTIONS "$<$<CONFIG:RelWithDebInfo,Release>:-O3;-fno-semantic-interposition;-DEIGEN_UNALIGNED_VECTORIZE=0>")
