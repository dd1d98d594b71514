add_library(teleop_controller_core controller_core.cpp controller_setup.cpp)
target_include_directories(teleop_controller_core PUBLIC ${PROJECT_SOURCE_DIR}/services)
target_link_libraries(teleop_controller_core PUBLIC teleop_robots teleop_control teleop_laws teleop_messages teleop_config
  teleop_interaction)

# The DDS node as a library, so the allocation tests can tick it.
add_library(teleop_controller_node controller_node.cpp)
target_link_libraries(teleop_controller_node PUBLIC teleop_controller_core teleop_runtime)

add_executable(teleop_controller main.cpp)
target_link_libraries(teleop_controller PRIVATE teleop_controller_node)
