# unit tests: one subfolder per library or service core
add_subdirectory(dds)
