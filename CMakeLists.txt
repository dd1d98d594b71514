cmake_minimum_required(VERSION 3.25)
# The default build, RelWithDebInfo, keeps line tables only (-g1): backtraces, perf and gdb's
# `bt` name file:line, while the full variable info (-g) cost 15% of the compile time and most of
# the link time (docs/building.md). -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g -DNDEBUG" restores it.
set(CMAKE_USER_MAKE_RULES_OVERRIDE ${CMAKE_CURRENT_SOURCE_DIR}/cmake/default_flags.cmake)
# The framework's version: the one place it is written (the installed package's version file,
# docs/building.md "Installed package").
project(teleop VERSION 0.2.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(TELEOP_BUILD_TESTS "Build the unit and integration tests" ON)
# On by default: deploy/bench runs them and deploy/test smoke-tests each (label `bench`); OFF saves
# their build time where only the services are wanted.
option(TELEOP_BUILD_BENCHMARKS "Build the benchmark programs (build/bin/*_benchmark, hop_benchmark)" ON)
# Set by deploy/sanitize (an ASan + UBSan build): leaves out the tests that cannot run under ASan
# (tests/unit/nodes interposes glibc's malloc, which ASan's allocator must own).
# The framework's libraries (common/, idl/) are shared libraries: a plugin (docs/extending.md) links
# the same libraries the services run, so its registrations reach the one registry of each kind the
# services read. OFF (static) only where no plugin is loaded: the fuzz build (tests/fuzz).
option(TELEOP_SHARED_LIBS "Build the framework's libraries as shared libraries (plugins need them)" ON)
option(TELEOP_SANITIZE "This build is instrumented with sanitizers (deploy/sanitize)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic)

include(cmake/build_speed.cmake)
include(cmake/package.cmake)

# Every dependency comes from Debian's archive; deploy/setup installs them. teleop_find_package is
# find_package(... REQUIRED), recorded for the installed teleopConfig.cmake (cmake/package.cmake).
teleop_find_package(CycloneDDS)          # cyclonedds-dev: C library, idlc_generate()
teleop_find_package(Eigen3 3.4 NO_MODULE) # libeigen3-dev
teleop_find_package(yaml-cpp)            # libyaml-cpp-dev: scenario files
teleop_find_package(nlohmann_json 3)     # nlohmann-json3-dev: summary.json, loop stats
teleop_find_package(CLI11)               # libcli11-dev: --help and option parsing of every executable

# All executables land in one folder so the launcher finds its services next to itself; the shared
# libraries in lib/ beside it. Programs find them through $ORIGIN/../lib, in the build folder, the
# installed prefix and a runtime image alike (so a copied bin/ + lib/ pair runs anywhere).
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(CMAKE_BUILD_RPATH_USE_ORIGIN ON)
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
# Every symbol bound at start-up (BIND_NOW): no lazy PLT resolution on a loop's first tick, and a
# missing symbol fails the start, not a run.
add_link_options(LINKER:-z,now)

add_subdirectory(idl)
# The message types' identity, announced by the host agents (docs/hosts.md): hosts whose builds
# have other types are refused before a run. Re-computed whenever the IDL changes.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/idl/teleop.idl)
file(SHA256 ${PROJECT_SOURCE_DIR}/idl/teleop.idl TELEOP_IDL_SHA256_FULL)
string(SUBSTRING "${TELEOP_IDL_SHA256_FULL}" 0 16 TELEOP_IDL_SHA256)
add_subdirectory(common)
add_subdirectory(services)
add_subdirectory(tools)

if(TELEOP_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()

if(TELEOP_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

# Last: they walk every target defined above; the package first (it makes the libraries
# position-independent, which decides their precompiled header).
teleop_install_package()
teleop_apply_build_speed()
