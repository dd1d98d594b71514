# Shared unless TELEOP_SHARED_LIBS is off (the top-level CMakeLists.txt says why).
set(BUILD_SHARED_LIBS ${TELEOP_SHARED_LIBS})
# Libraries shared by every service:
#   core     fixed-capacity Eigen types, the registry of the extension mechanism, the version
#   plugin   plugins: the entry a lab's shared library defines and its loader (docs/extending.md)
#   robots   robot models (parameter structs + free functions), friction, integrators, simulated robot
#   dds      the only code that touches the Cyclone DDS C API: RAII entities, QoS profiles, errors
#   config   scenario files: the types, field reader and schema nodes (teleop_config_base, below
#            control), and the loader with its schema tree (teleop_config, above the laws)
#   control  control building blocks, reference generators, task-to-joint mapping; control/laws:
#            the law registry and the built-in laws (teleop_laws, docs/extending.md)
#   interaction the interaction registries: environments, operator models, bilateral architectures
#            and their built-ins (teleop_interaction, docs/bilateral.md)
#   runtime  periodic loops with timing statistics, CSV recording, the common service lifecycle
#   runfolder the run folder's schema: CSV columns and loop.json fields with units
#   analysis run-folder analysis: tracking errors and loop figures for summary.json
#   process  child-process supervision (the launcher's and the host agents')
#   recording the MCAP writer of recorded DDS traffic (no DDS; zstd)
add_subdirectory(core)
add_subdirectory(plugin)
add_subdirectory(robots)
add_subdirectory(dds)
add_subdirectory(config)
add_subdirectory(control)
add_subdirectory(interaction)
add_subdirectory(runfolder)
add_subdirectory(runtime)
add_subdirectory(analysis)
add_subdirectory(process)
add_subdirectory(recording)
