# The installed package (docs/building.md, "Installed package"): install_test.py installs this build
# to a temporary prefix, builds consumer/ against it with find_package and compares its output with
# that of the same source built here, in the tree (omni_gravity_in_tree); then runs the installed
# launcher (--check, and a lockstep run compared with the tree's). Then the lab's example,
# examples/lab_plugin: built against a second prefix with find_package, its own tests run, its scenario
# run by the installed launcher and services that load its plugin, its figures checked, and a missing
# plugin refused. It builds nothing of the framework: `cmake --install` copies what the build made.
add_executable(omni_gravity_in_tree consumer/omni_gravity.cpp)
target_link_libraries(omni_gravity_in_tree PRIVATE teleop_robots teleop_control)

add_test(NAME install.Package COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/install_test.py -v)
set_tests_properties(install.Package PROPERTIES
  ENVIRONMENT "BUILD_DIR=${PROJECT_BINARY_DIR};TELEOP_VERSION=${PROJECT_VERSION}"
  LABELS integration
  TIMEOUT 300)
# Not RUN_SERIAL: it builds and runs lockstep scenarios only, whose figures the host's load cannot
# change, so it runs beside the unit tests.
