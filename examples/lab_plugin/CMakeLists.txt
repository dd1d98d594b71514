# A lab's own robot model (planar_arm), simulated device (planar_arm_rk4) and control law
# (filtered_pd) as one plugin, liblab_plugin.so, built against an installed framework and outside its
# build (README.md):
#   cmake -S examples/lab_plugin -B B -DCMAKE_PREFIX_PATH=P && cmake --build B && ctest --test-dir B
cmake_minimum_required(VERSION 3.25)
project(lab_plugin CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

# The version this project is written for: 0.1.x, not 0.2 (before 1.0 a minor version may change the API).
find_package(teleop 0.2 REQUIRED)
message(STATUS "teleop ${teleop_VERSION} from ${teleop_DIR}")

# The components, position-independent so that the plugin (a shared module) and the tests link the
# same objects.
add_library(lab_components STATIC planar_arm.cpp planar_arm_rk4.cpp filtered_pd.cpp)
set_target_properties(lab_components PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(lab_components PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lab_components PUBLIC teleop::plugin teleop::laws teleop::control teleop::robots teleop::config_base)
target_compile_options(lab_components PUBLIC -Wall -Wextra)

# The plugin: liblab_plugin.so in the build folder, beside the scenario that names it. Linked with
# --no-undefined, so that a symbol missing from the framework's libraries fails here, not at dlopen.
add_library(lab_plugin MODULE plugin.cpp)
target_link_libraries(lab_plugin PRIVATE lab_components)
target_link_options(lab_plugin PRIVATE LINKER:--no-undefined)
set_target_properties(lab_plugin PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# The scenario, with the plugin's file name as the platform spells it (liblab_plugin.so).
set(LAB_PLUGIN_FILE_NAME ${CMAKE_SHARED_MODULE_PREFIX}lab_plugin${CMAKE_SHARED_MODULE_SUFFIX})
configure_file(lab_arm.yaml.in ${CMAKE_BINARY_DIR}/lab_arm.yaml @ONLY)

# The identity tests (tests/): the model's, the device's, the law's, and the plugin's entry and scenario.
option(LAB_PLUGIN_BUILD_TESTS "Build lab_plugin_tests (GoogleTest)" ON)
if(LAB_PLUGIN_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  include(GoogleTest)
  # plugin.cpp once more: the tests register the components through the plugin's own entry.
  add_executable(lab_plugin_tests tests/planar_arm_test.cpp tests/planar_arm_rk4_test.cpp tests/filtered_pd_test.cpp
                 tests/plugin_test.cpp tests/alloc_counter.cpp plugin.cpp)
  target_link_libraries(lab_plugin_tests PRIVATE lab_components teleop::config teleop::inputs GTest::gtest_main
                        ${CMAKE_DL_LIBS})
  target_compile_definitions(lab_plugin_tests PRIVATE LAB_PLUGIN_FILE="$<TARGET_FILE:lab_plugin>"
                             LAB_ARM_YAML="${CMAKE_BINARY_DIR}/lab_arm.yaml")
  add_dependencies(lab_plugin_tests lab_plugin)
  gtest_discover_tests(lab_plugin_tests)
endif()
