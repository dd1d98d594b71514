# What every test program may link: teleop_test_paths, the source and program folders
# (test_paths.hpp), the only object that is compiled with absolute paths.
add_library(teleop_test_paths STATIC test_paths.cpp)
target_include_directories(teleop_test_paths PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(teleop_test_paths PRIVATE
  TELEOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  TELEOP_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
