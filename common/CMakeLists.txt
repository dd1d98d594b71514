# Libraries shared by every service. Dependency order: core <- robots, control <- config <- runtime;
# dds is the only library that touches the Cyclone C API.
add_subdirectory(core)
add_subdirectory(robots)
add_subdirectory(dds)
add_subdirectory(control)
add_subdirectory(config)
add_subdirectory(runtime)
add_subdirectory(analysis)
