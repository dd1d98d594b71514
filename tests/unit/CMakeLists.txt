# unit tests: one subfolder per library or service core
add_subdirectory(dds)
add_subdirectory(analysis)
add_subdirectory(robots)
add_subdirectory(launcher)
add_subdirectory(config)
add_subdirectory(runtime)
add_subdirectory(control)
add_subdirectory(services)
