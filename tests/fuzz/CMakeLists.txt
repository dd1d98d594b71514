# The libFuzzer harnesses (issue 12, item 6), a project of their own: built with clang (libFuzzer,
# ASan and UBSan) into a separate build folder, while the main build uses g++. deploy/fuzz
# configures, builds and runs them (docs/testing.md, "Fuzzing").
#   cmake -S tests/fuzz -B build-fuzz -G Ninja -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14
cmake_minimum_required(VERSION 3.25)
project(teleop_fuzz LANGUAGES C CXX)
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "tests/fuzz needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++-14")
endif()

# Every object of the project is instrumented for coverage and checked by ASan and UBSan (any
# undefined behaviour aborts: -fno-sanitize-recover); only the harnesses link libFuzzer's main.
set(TELEOP_BUILD_TESTS OFF CACHE BOOL "the fuzz build has no unit tests" FORCE)
set(TELEOP_USE_PCH OFF CACHE BOOL "no precompiled header in the fuzz build" FORCE)
# Static libraries: the harnesses load no plugin (the loader harness refuses `plugins:`).
set(TELEOP_SHARED_LIBS OFF CACHE BOOL "the fuzz build loads no plugin" FORCE)
add_compile_options(-fsanitize=address,undefined,fuzzer-no-link -fno-sanitize-recover=undefined
                    -fno-omit-frame-pointer)
add_link_options(-fsanitize=address,undefined)
add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/../.. teleop EXCLUDE_FROM_ALL)

set(CMAKE_CXX_STANDARD 20)  # as the project's (its CMakeLists.txt sets it in its own scope)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_executable(scenario_loader_fuzzer scenario_loader_fuzzer.cpp)
target_link_libraries(scenario_loader_fuzzer PRIVATE teleop_config teleop_control teleop_robots)
target_compile_definitions(scenario_loader_fuzzer PRIVATE TELEOP_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../..")
target_link_options(scenario_loader_fuzzer PRIVATE -fsanitize=fuzzer)

add_executable(message_checks_fuzzer message_checks_fuzzer.cpp)
target_link_libraries(message_checks_fuzzer PRIVATE teleop_messages)
target_link_options(message_checks_fuzzer PRIVATE -fsanitize=fuzzer)
