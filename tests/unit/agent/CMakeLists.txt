set_property(DIRECTORY PROPERTY LABELS unit agent)
# The host agent protocol without DDS: the launcher's RemoteHosts and an AgentCore over an
# in-memory transport, with fake services (the launcher tests' child behind teleop_<kind> links).
add_executable(teleop_agent_tests agent_test.cpp)
target_include_directories(teleop_agent_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/launcher)
target_link_libraries(teleop_agent_tests PRIVATE teleop_agent_core teleop_launcher_core teleop_test_paths GTest::gtest_main)
add_dependencies(teleop_agent_tests launcher_test_child)
gtest_discover_tests(teleop_agent_tests DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60)
