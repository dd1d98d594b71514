# Every test of this folder carries the labels `unit` and `plugin` (a directory property).
set_property(DIRECTORY PROPERTY LABELS unit plugin)
# The plugin loader (common/plugin) against real shared libraries: one good plugin and one per
# refusal, all from test_plugin.cpp (TEST_PLUGIN_VARIANT), in build/lib/test_plugins/.
set(teleop_test_plugin_variants good other_version other_idl no_entry throws taken_law undefined_symbol same_name)
set(teleop_test_plugins "")
foreach(variant IN LISTS teleop_test_plugin_variants)
  list(FIND teleop_test_plugin_variants ${variant} index)
  set(target teleop_test_plugin_${variant})
  add_library(${target} MODULE test_plugin.cpp)
  # Each its own plugin name, but same_name: the good one's, from another file.
  set(name test_plugin)
  if(NOT variant MATCHES "^(good|same_name)$")
    set(name ${variant}_plugin)
  endif()
  target_compile_definitions(${target} PRIVATE TEST_PLUGIN_VARIANT=${index} TEST_PLUGIN_NAME="${name}")
  target_link_libraries(${target} PRIVATE teleop_laws teleop_plugin)
  set_target_properties(${target} PROPERTIES PREFIX "" OUTPUT_NAME ${variant}
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_LIBRARY_OUTPUT_DIRECTORY}/test_plugins)
  list(APPEND teleop_test_plugins ${target})
endforeach()

add_executable(teleop_plugin_tests loader_test.cpp)
target_link_libraries(teleop_plugin_tests PRIVATE teleop_plugin teleop_config teleop_laws teleop_test_paths
  teleop_itest_process GTest::gtest_main)
target_include_directories(teleop_plugin_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/common
  ${PROJECT_SOURCE_DIR}/tests/unit/config ${PROJECT_SOURCE_DIR}/tests/integration)
add_dependencies(teleop_plugin_tests ${teleop_test_plugins} teleop_launch)
gtest_discover_tests(teleop_plugin_tests TEST_PREFIX "plugin." DISCOVERY_TIMEOUT 30)
