add_subdirectory(support)
add_subdirectory(unit)
add_subdirectory(integration)
add_subdirectory(deploy)
add_subdirectory(bench)
add_subdirectory(install)

# Fuzzing (tests/fuzz, docs/testing.md): the libFuzzer harnesses built with the project's compiler as
# plain programs that replay the committed corpus (tests/fuzz/corpus/<target>, grown by deploy/fuzz) and,
# for the loader, every shipped scenario; a harness that finds a broken property aborts. The campaigns
# themselves (clang, ASan + UBSan, build-fuzz/) are deploy/fuzz's, which .ci/run runs briefly.
add_executable(scenario_loader_replay fuzz/replay_main.cpp fuzz/scenario_loader_fuzzer.cpp)
target_link_libraries(scenario_loader_replay PRIVATE teleop_config teleop_control teleop_robots)
# Only the harness gets the path (test_paths.hpp says why): it is compiled by deploy/fuzz's clang
# project too, which has no teleop_test_paths.
set_source_files_properties(fuzz/scenario_loader_fuzzer.cpp PROPERTIES
  COMPILE_DEFINITIONS TELEOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_executable(message_checks_replay fuzz/replay_main.cpp fuzz/message_checks_fuzzer.cpp)
target_link_libraries(message_checks_replay PRIVATE teleop_messages)
add_test(NAME fuzz.replay_loader
         COMMAND scenario_loader_replay ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/loader
                 ${PROJECT_SOURCE_DIR}/deploy/scenarios ${PROJECT_SOURCE_DIR}/deploy/scenarios/examples
                 ${CMAKE_CURRENT_SOURCE_DIR}/integration/scenarios)
add_test(NAME fuzz.replay_messages COMMAND message_checks_replay ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/messages)
set_tests_properties(fuzz.replay_loader fuzz.replay_messages PROPERTIES LABELS "unit;fuzz" TIMEOUT 300)

# Benchmark smoke tests (label bench): each benchmark's --quick run, checking its JSON's shape and
# that its figures are finite and positive, never their size.
add_test(NAME bench.scale COMMAND ${PROJECT_SOURCE_DIR}/tests/bench/scale_smoke.py ${PROJECT_BINARY_DIR})
set_tests_properties(bench.scale PROPERTIES LABELS bench RUN_SERIAL TRUE TIMEOUT 600)
