# Integration tests: the real service executables, started as separate processes, talking over
# real DDS (loopback). Each run uses its own DDS domain and partition, so they cannot disturb each
# other, but they are timing-sensitive and share two cores: run them one at a time.
add_executable(teleop_integration_tests
  process.cpp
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
)
target_link_libraries(teleop_integration_tests PRIVATE teleop_dds teleop_runtime teleop_runfolder teleop_analysis
  nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(teleop_integration_tests PRIVATE
  TELEOP_BIN_DIR="${PROJECT_BINARY_DIR}/bin"
  TELEOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(teleop_integration_tests
  DISCOVERY_TIMEOUT 30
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
target_compile_definitions(teleop_integration_tests PRIVATE TYPE_EVOLUTION_PEER="$<TARGET_FILE:type_evolution_peer_v2>")
