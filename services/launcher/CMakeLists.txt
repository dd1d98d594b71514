# teleop_launch: starts the services of a scenario, supervises the run, writes summary.json.
# The core (process supervision, run flow) has no DDS; only dds_run_control.cpp uses the DDS layer.
add_library(teleop_launcher_core STATIC
  run_session.cpp
  run_session_remote.cpp
  launcher.cpp
  fleet.cpp
  remote_hosts.cpp
  fetch_run.cpp
  security.cpp
  startup_checks.cpp
  traffic_recording.cpp
)
target_include_directories(teleop_launcher_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# teleop_loop for the stop signals, teleop_dds_env for the Cyclone configuration default (no DDS); the
# services' DDS-free cores for the start-up checks every run and --check make (startup_checks.hpp).
target_link_libraries(teleop_launcher_core PUBLIC teleop_process teleop_agent_protocol teleop_runfolder teleop_runfolder_scenario teleop_config teleop_analysis teleop_loop teleop_dds_env
  teleop_controller_core teleop_plant_core teleop_station_core teleop_delay_estimator_core)

# The RunControl writer over DDS (the launcher's only DDS code).
add_library(teleop_launcher_dds STATIC dds_run_control.cpp)
target_include_directories(teleop_launcher_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(teleop_launcher_dds PUBLIC teleop_dds)

add_executable(teleop_launch main.cpp)
target_link_libraries(teleop_launch PRIVATE teleop_launcher_core teleop_launcher_dds teleop_agent_dds teleop_plugin CLI11::CLI11)
