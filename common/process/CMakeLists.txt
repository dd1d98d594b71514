# Child-process supervision (start, stdout protocol lines, exits, stop with nothing left running):
# the launcher's for the services on its host, each host agent's for the services on its host.
# realtime_priority: the supervisors above their FIFO services while a run lasts.
# own_bin_dir: the folder the services are started from (and an installed tree's data is found from).
add_library(teleop_process supervisor.cpp realtime_priority.cpp own_bin_dir.cpp)
target_include_directories(teleop_process PUBLIC ${PROJECT_SOURCE_DIR}/common)
