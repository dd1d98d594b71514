# Command-line tools that are not services (no DDS): design-time helpers.
add_subdirectory(linearize)
add_subdirectory(runfolder_schema)
