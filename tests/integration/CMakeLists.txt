# Integration tests: the real service executables, started as separate processes, talking over
# real DDS (loopback). Each run uses its own DDS domain and partition, so they cannot disturb each
# other; those on the host clock are timing-sensitive and share two cores, so they run one at a time.
# The helpers that start the real executables (process.hpp), shared by both test programs.
add_library(teleop_itest_process STATIC process.cpp)
target_link_libraries(teleop_itest_process PUBLIC teleop_analysis teleop_test_paths nlohmann_json::nlohmann_json GTest::gtest)

add_executable(teleop_integration_tests
  seed002_test.cpp
  plant_bad_input_test.cpp
  delay_test.cpp
  joint_station_test.cpp
  seed000_test.cpp
  seed002_appA_test.cpp
  lockstep_test.cpp
  hosts_test.cpp
  type_evolution_test.cpp
  realtime_options_test.cpp
  faults_test.cpp
  foreign_writer_test.cpp
  security_test.cpp
  crash_log_test.cpp
  disk_full_test.cpp
  bilateral_test.cpp
  seed002_appB_test.cpp
  seed003_test.cpp
  cli_test.cpp
  recording_test.cpp
  replay_test.cpp
  interop_test.cpp
  live_view_test.cpp
)
target_link_libraries(teleop_integration_tests PRIVATE teleop_itest_process teleop_dds teleop_runtime teleop_runfolder
  teleop_analysis teleop_parallel nlohmann_json::nlohmann_json GTest::gtest_main)
# The seed experiments run in lockstep: their figures do not depend on the host's load (docs/time.md;
# Lockstep.* checks it with every core busy), so they run beside the unit tests and each other. The
# rest (real time, namespace hosts, faults timed on the host clock, fixed domains) run one at a time.
set(teleop_lockstep_suites
  "Seed002Exp1.*:Seed002Exp2.*:Seed002Exp2Literal.*:Seed002Exp3.*:Seed002Exp4.*:Seed000.*:Seed002AppendixA.*:DiskBudgetOfARealRun.*:Bilateral.*:Seed002AppendixB.*:Seed003.*:Recording.*:Replay.*:Interop.Fast*:Interop.AFastDdsReader*")
gtest_discover_tests(teleop_integration_tests
  DISCOVERY_TIMEOUT 30 TEST_FILTER "${teleop_lockstep_suites}"
  PROPERTIES LABELS integration TIMEOUT 300)
gtest_discover_tests(teleop_integration_tests
  DISCOVERY_TIMEOUT 30 TEST_FILTER "-${teleop_lockstep_suites}"
  PROPERTIES RUN_SERIAL TRUE LABELS integration TIMEOUT 300)

# Type evolution (docs/hosts.md#builds): a peer built from idl/teleop.idl's JointState with one
# member appended, as a newer build would have it, generated here from the real IDL so the two
# cannot drift.
file(READ ${PROJECT_SOURCE_DIR}/idl/teleop.idl teleop_idl_text)
string(REGEX MATCH "@appendable struct JointState {[^}]*};" joint_state_v1 "${teleop_idl_text}")
if(NOT joint_state_v1)
  message(FATAL_ERROR "tests/integration: no '@appendable struct JointState { ... };' in idl/teleop.idl")
endif()
string(REPLACE "};" "  double appended_in_v2;              // the newer build's member\n    };" joint_state_v2
       "${joint_state_v1}")
# Written through configure_file(COPYONLY), which replaces the file only when its text changed, so
# the peer is not rebuilt on every configure.
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/type_evolution/joint_state_v2.idl.new
     "// Generated from idl/teleop.idl by tests/integration/CMakeLists.txt: JointState plus one member.\n"
     "module teleop { module msg {\n    typedef string<31> RobotId;\n    typedef double JointArray[7];\n"
     "    ${joint_state_v2}\n}; };\n")
configure_file(${CMAKE_CURRENT_BINARY_DIR}/type_evolution/joint_state_v2.idl.new
               ${CMAKE_CURRENT_BINARY_DIR}/type_evolution/joint_state_v2.idl COPYONLY)
idlc_generate(TARGET joint_state_v2_idl FILES ${CMAKE_CURRENT_BINARY_DIR}/type_evolution/joint_state_v2.idl)
add_executable(type_evolution_peer_v2 type_evolution/peer_v2.c)
target_link_libraries(type_evolution_peer_v2 PRIVATE joint_state_v2_idl CycloneDDS::ddsc)
add_dependencies(teleop_integration_tests type_evolution_peer_v2)
# hosts_test.cpp sends the loader tests' good plugin to the namespace hosts (tests/unit/plugin).
add_dependencies(teleop_integration_tests teleop_test_plugin_good)
# recording_test.cpp runs the recorder beside a run.
add_dependencies(teleop_integration_tests teleop_record teleop)

# Runs over several hosts in real containers (containers_test.cpp, docs/compose.md). Three fixtures
# around them: the engine (deploy/engine up starts dockerd when none answers, `down` stops only that
# one; the base image debian:12 is pulled, or made once with debootstrap and kept by the engine),
# and the image of this build's binaries (deploy/compose --from-build --build, its size and build
# time printed). Without an engine that can be started the tests fail saying why.
set(teleop_container_image teleop-itest:latest)
add_test(NAME containers.engine_up
  COMMAND sh -c "'${PROJECT_SOURCE_DIR}/deploy/engine' up && '${PROJECT_SOURCE_DIR}/deploy/engine' base")
add_test(NAME containers.engine_down COMMAND ${PROJECT_SOURCE_DIR}/deploy/engine down)
add_test(NAME containers.image
  COMMAND sh -c "'${CMAKE_COMMAND}' --build '${PROJECT_BINARY_DIR}' --target teleop_launch teleop_agent teleop_station \
teleop_plant teleop_controller teleop_delay_estimator && '${PROJECT_SOURCE_DIR}/deploy/compose' \
'${PROJECT_SOURCE_DIR}/deploy/scenarios/seed002_exp2_three_hosts.yaml' '${CMAKE_CURRENT_BINARY_DIR}/container_image' \
--from-build --build --image ${teleop_container_image}")
set_tests_properties(containers.engine_up PROPERTIES FIXTURES_SETUP docker_engine RUN_SERIAL TRUE
  LABELS "integration;containers" TIMEOUT 300)
set_tests_properties(containers.engine_down PROPERTIES FIXTURES_CLEANUP docker_engine RUN_SERIAL TRUE
  LABELS "integration;containers")
set_tests_properties(containers.image PROPERTIES FIXTURES_SETUP docker_image FIXTURES_REQUIRED docker_engine
  ENVIRONMENT BUILD_DIR=${PROJECT_BINARY_DIR} RUN_SERIAL TRUE LABELS "integration;containers" TIMEOUT 600)

add_executable(teleop_container_tests containers_test.cpp)
target_link_libraries(teleop_container_tests PRIVATE teleop_itest_process GTest::gtest_main)
target_compile_definitions(teleop_container_tests PRIVATE
  TELEOP_CONTAINER_IMAGE="${teleop_container_image}")
# Found in the source at configure time (not discovered after the build) so that the list-valued
# properties below reach every test whole.
gtest_add_tests(TARGET teleop_container_tests TEST_LIST teleop_container_tests_list)
set_tests_properties(${teleop_container_tests_list} PROPERTIES RUN_SERIAL TRUE LABELS "integration;containers"
  TIMEOUT 300 FIXTURES_REQUIRED "docker_engine;docker_image")

# The second DDS vendor of the interop tests (interop_test.cpp, docs/topics.md#interop): eProsima
# Fast DDS 2.9 from Debian (libfastrtps-dev, deploy/setup), its types generated by Debian's
# fastddsgen from idl/teleop.idl itself at build time, so the peer cannot drift from our messages.
find_package(fastrtps REQUIRED)
find_program(FASTDDSGEN fastddsgen REQUIRED)
set(fastdds_gen_dir ${CMAKE_CURRENT_BINARY_DIR}/fastdds_peer)
set(fastdds_gen ${fastdds_gen_dir}/teleop.cxx ${fastdds_gen_dir}/teleopPubSubTypes.cxx)
add_custom_command(OUTPUT ${fastdds_gen}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${fastdds_gen_dir}
  COMMAND ${FASTDDSGEN} -replace -d ${fastdds_gen_dir} ${PROJECT_SOURCE_DIR}/idl/teleop.idl
  DEPENDS ${PROJECT_SOURCE_DIR}/idl/teleop.idl
  COMMENT "fastddsgen: the Fast DDS peer's types from idl/teleop.idl")
# And ROS 2's messages of the ROS 2 mode (idl/ros2.idl). fastddsgen 2.3 compares identifiers without
# case across a module, so a member `pose_` of type `Pose_` is refused: its copy names those three
# members otherwise, which plain CDR (XCDR1, names not on the wire) does not see.
file(READ ${PROJECT_SOURCE_DIR}/idl/ros2.idl ros2_idl_text)
string(REPLACE "Pose_ pose_;" "Pose_ pose_field_;" ros2_idl_text "${ros2_idl_text}")
string(REPLACE "Twist_ twist_;" "Twist_ twist_field_;" ros2_idl_text "${ros2_idl_text}")
string(REPLACE "Wrench_ wrench_;" "Wrench_ wrench_field_;" ros2_idl_text "${ros2_idl_text}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/ros2_fastdds.idl.new "${ros2_idl_text}")
configure_file(${CMAKE_CURRENT_BINARY_DIR}/ros2_fastdds.idl.new ${CMAKE_CURRENT_BINARY_DIR}/ros2_fastdds.idl COPYONLY)
set(fastdds_ros2_gen ${fastdds_gen_dir}/ros2_fastdds.cxx ${fastdds_gen_dir}/ros2_fastddsPubSubTypes.cxx)
add_custom_command(OUTPUT ${fastdds_ros2_gen}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${fastdds_gen_dir}
  COMMAND ${FASTDDSGEN} -replace -d ${fastdds_gen_dir} ${CMAKE_CURRENT_BINARY_DIR}/ros2_fastdds.idl
  DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/ros2_fastdds.idl
  COMMENT "fastddsgen: the Fast DDS peer's ROS 2 types from idl/ros2.idl")
list(APPEND fastdds_gen ${fastdds_ros2_gen})
add_executable(fastdds_peer fastdds_peer/peer.cpp ${fastdds_gen})
target_include_directories(fastdds_peer PRIVATE ${fastdds_gen_dir})
target_link_libraries(fastdds_peer PRIVATE fastrtps)
# Not the project's code: no unity build, no precompiled header, and the generated code's warnings are its own.
set_target_properties(fastdds_peer PROPERTIES UNITY_BUILD OFF DISABLE_PRECOMPILE_HEADERS ON)
target_compile_options(fastdds_peer PRIVATE -w)
add_dependencies(teleop_integration_tests fastdds_peer)
