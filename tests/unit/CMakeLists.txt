# unit tests: one subfolder per library or service core
add_subdirectory(dds)
add_subdirectory(analysis)
add_subdirectory(launcher)
