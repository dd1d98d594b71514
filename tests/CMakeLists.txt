add_subdirectory(unit)
add_subdirectory(integration)
add_subdirectory(deploy)
add_subdirectory(bench)

# Fuzzing (tests/fuzz, docs/testing.md): each libFuzzer harness runs for 60 s in its own clang
# build (ASan + UBSan, build-fuzz/, built by deploy/fuzz on first use); a crash, a hang, a leak or
# any exception but ScenarioError out of the loader fails the test. The first of them builds.
foreach(harness loader messages)
  add_test(NAME fuzz.${harness} COMMAND ${PROJECT_SOURCE_DIR}/deploy/fuzz --seconds 60 --target ${harness})
  set_tests_properties(fuzz.${harness} PROPERTIES LABELS fuzz RUN_SERIAL TRUE TIMEOUT 2400)
endforeach()

# Benchmark smoke tests (label bench): each benchmark's --quick run, checking its JSON's shape and
# that its figures are finite and positive, never their size.
add_test(NAME bench.scale COMMAND ${PROJECT_SOURCE_DIR}/tests/bench/scale_smoke.py ${PROJECT_BINARY_DIR})
set_tests_properties(bench.scale PROPERTIES LABELS bench RUN_SERIAL TRUE TIMEOUT 600)
