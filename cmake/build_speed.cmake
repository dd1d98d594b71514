# Build-time settings: ccache when installed, one precompiled header shared by every C++ target, and
# unity builds of the libraries and services.
#
# Why: most translation units include Eigen/Core and the standard library, and the costliest part of
# compiling them is parsing those headers again and again (docs/building.md has the measurements).

option(TELEOP_USE_CCACHE "Compile through ccache when it is installed" ON)
option(TELEOP_USE_PCH "Precompile Eigen/Core and the standard headers once for every C++ target" ON)
# Unity builds of the libraries and services (not the tests): the sources of one target are compiled
# in batches, so the Eigen, json and yaml-cpp templates they share are instantiated once per batch
# instead of once per file. That is where most of the compile time went (docs/building.md); the
# price is that touching one file recompiles its batch. Names at file scope (anonymous namespaces
# included) must therefore be unique within a target.
option(TELEOP_UNITY_BUILD "Compile each library's and service's sources in batches (CMake unity build)" ON)

if(TELEOP_USE_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  find_program(TELEOP_CCACHE_PROGRAM ccache)
  if(TELEOP_CCACHE_PROGRAM)
    # The precompiled header is compiled with other -D flags than some consumers and carries time
    # macros; ccache must be told that both are harmless (its manual, "Precompiled headers").
    set(CMAKE_CXX_COMPILER_LAUNCHER
        ${CMAKE_COMMAND} -E env CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime
        ${TELEOP_CCACHE_PROGRAM})
    set(CMAKE_C_COMPILER_LAUNCHER ${TELEOP_CCACHE_PROGRAM})
  endif()
endif()

# Called once at the end of the top-level CMakeLists.txt: gives every C++ library and executable the
# one precompiled header of target teleop_pch (REUSE_FROM: it is compiled once, not once per target)
# and, outside tests/, the unity build.
function(teleop_apply_build_speed)
  if(NOT TELEOP_USE_PCH)
    return()
  endif()
  add_library(teleop_pch OBJECT ${PROJECT_SOURCE_DIR}/cmake/pch.cpp)
  target_link_libraries(teleop_pch PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json)
  target_precompile_headers(teleop_pch PRIVATE
    <algorithm> <array> <chrono> <cmath> <cstdint> <functional> <map> <memory> <optional>
    <sstream> <stdexcept> <string> <string_view> <vector>
    <Eigen/Core>
    <nlohmann/json_fwd.hpp>)
  set(pending ${PROJECT_SOURCE_DIR})
  while(pending)
    list(POP_FRONT pending dir)
    get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
    list(APPEND pending ${subdirs})
    get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
    foreach(target IN LISTS targets)
      get_target_property(type ${target} TYPE)
      if(NOT type MATCHES "^(STATIC_LIBRARY|OBJECT_LIBRARY|EXECUTABLE)$" OR target STREQUAL teleop_pch)
        continue()
      endif()
      # Only targets with C++ sources (teleop_idl is C).
      get_target_property(sources ${target} SOURCES)
      list(FILTER sources INCLUDE REGEX "\\.cpp$")
      get_target_property(target_dir ${target} SOURCE_DIR)
      if(sources AND TELEOP_UNITY_BUILD AND NOT target_dir MATCHES "^${PROJECT_SOURCE_DIR}/tests(/|$)")
        set_target_properties(${target} PROPERTIES UNITY_BUILD ON)
      endif()
      if(sources)
        target_precompile_headers(${target} REUSE_FROM teleop_pch)
        # The consumer needs Eigen's include path for the header text behind the PCH.
        target_link_libraries(${target} PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json)
      endif()
    endforeach()
  endwhile()
endfunction()
