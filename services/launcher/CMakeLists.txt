# teleop_launch: starts the services of a scenario, supervises the run, writes summary.json.
# The core (process supervision, run flow) has no DDS; only dds_run_control.cpp uses the DDS layer.
add_library(teleop_launcher_core STATIC
  supervisor.cpp
  launcher.cpp
)
target_include_directories(teleop_launcher_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(teleop_launcher_core PUBLIC teleop_config teleop_analysis)
# The repository, to find deploy/cyclonedds/loopback.xml (override: TELEOP_CYCLONEDDS_CONFIG).
target_compile_definitions(teleop_launcher_core PRIVATE TELEOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The RunControl writer over DDS (the launcher's only DDS code).
add_library(teleop_launcher_dds STATIC dds_run_control.cpp)
target_include_directories(teleop_launcher_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(teleop_launcher_dds PUBLIC teleop_dds)

add_executable(teleop_launch main.cpp)
target_link_libraries(teleop_launch PRIVATE teleop_launcher_core teleop_launcher_dds CLI11::CLI11)
