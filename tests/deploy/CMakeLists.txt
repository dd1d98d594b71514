# deploy/compose (docs/compose.md): the compose set of a scenario over three hosts, validated with
# `docker-compose config` (no Docker engine needed). The generator runs teleop_launch --cyclone-config
# and the test teleop_launch --check, so teleop_launch is brought up to date first: CTest builds
# nothing itself, hence the build step as a fixture (CMake's documented way to build a test's
# dependency).
add_test(NAME deploy.Compose.build_teleop_launch
  COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target teleop_launch)
set_tests_properties(deploy.Compose.build_teleop_launch PROPERTIES
  FIXTURES_SETUP deploy_teleop_launch
  LABELS unit)

add_test(NAME deploy.Compose COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/compose_test.py -v)
set_tests_properties(deploy.Compose PROPERTIES
  ENVIRONMENT BUILD_DIR=${PROJECT_BINARY_DIR}
  FIXTURES_REQUIRED deploy_teleop_launch
  LABELS unit
  TIMEOUT 120)

# deploy/sweep --quick (docs/sweeps.md): a few lockstep points of deploy/sweeps/delay.yaml run for real,
# the table's shape checked (never its figures' size). The services are built first, as above.
add_test(NAME deploy.Sweep.build_services
  COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target teleop_launch teleop_station teleop_plant
          teleop_controller teleop_delay_estimator)
set_tests_properties(deploy.Sweep.build_services PROPERTIES FIXTURES_SETUP deploy_sweep_services LABELS bench)
add_test(NAME deploy.Sweep.Quick COMMAND python3 ${PROJECT_SOURCE_DIR}/deploy/sweep_tool/tests/test_smoke.py -v)
set_tests_properties(deploy.Sweep.Quick PROPERTIES
  ENVIRONMENT BUILD_DIR=${PROJECT_BINARY_DIR}
  FIXTURES_REQUIRED deploy_sweep_services
  LABELS "bench;sweep"
  TIMEOUT 600)
