# Core (no DDS) as a library so unit tests link it directly; the node and main add the DDS wiring.
add_library(teleop_delay_estimator_core estimator_core.cpp estimator_setup.cpp)
target_include_directories(teleop_delay_estimator_core PUBLIC ${PROJECT_SOURCE_DIR}/services)
target_link_libraries(teleop_delay_estimator_core PUBLIC teleop_config)

# The DDS node as a library, so the allocation tests can tick it.
add_library(teleop_delay_estimator_node estimator_node.cpp)
target_link_libraries(teleop_delay_estimator_node PUBLIC teleop_delay_estimator_core teleop_runtime)

add_executable(teleop_delay_estimator main.cpp)
target_link_libraries(teleop_delay_estimator PRIVATE teleop_delay_estimator_node)
