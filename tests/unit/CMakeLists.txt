# unit tests: one subfolder per library or service core
add_subdirectory(dds)
add_subdirectory(analysis)
add_subdirectory(robots)
add_subdirectory(launcher)
