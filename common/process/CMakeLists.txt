# Child-process supervision (start, stdout protocol lines, exits, stop with nothing left running):
# the launcher's for the services on its host, each host agent's for the services on its host.
add_library(teleop_process STATIC supervisor.cpp)
target_include_directories(teleop_process PUBLIC ${PROJECT_SOURCE_DIR}/common)
