# Libraries shared by every service:
#   core     fixed-capacity Eigen types
#   robots   robot models (parameter structs + free functions), friction, integrators, simulated robot
#   dds      the only code that touches the Cyclone DDS C API: RAII entities, QoS profiles, errors
#   config   scenario files: parsing and validation
#   control  control laws, reference generators, task-to-joint mapping
#   runtime  periodic loops with timing statistics, CSV recording, the common service lifecycle
#   runfolder the run folder's schema: CSV columns and loop.json fields with units
#   analysis run-folder analysis: tracking errors and loop figures for summary.json
#   process  child-process supervision (the launcher's and the host agents')
add_subdirectory(core)
add_subdirectory(robots)
add_subdirectory(dds)
add_subdirectory(config)
add_subdirectory(control)
add_subdirectory(runfolder)
add_subdirectory(runtime)
add_subdirectory(analysis)
add_subdirectory(process)
