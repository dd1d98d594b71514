# The run folder's schema: CSV columns per service kind, loop.json fields and summary.json keys, with units. No DDS, no
# Eigen: the nodes, the analysis, the tests and teleop_runfolder_schema all use it.
add_library(teleop_runfolder schema.cpp summary_keys.cpp atomic_file.cpp)
target_include_directories(teleop_runfolder PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(teleop_runfolder PRIVATE nlohmann_json::nlohmann_json)

# The run folder as a scenario makes it: each service's CSV columns and the run's disk budget
# (the nodes open their logs with the first, the launcher and the host agents check the second). A
# controller's law adds the columns its registry entry declares (teleop_laws).
add_library(teleop_runfolder_scenario service_columns.cpp disk_budget.cpp)
target_include_directories(teleop_runfolder_scenario PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(teleop_runfolder_scenario PUBLIC teleop_runfolder teleop_config teleop_laws)
