# Build-time settings: ccache when installed, the precompiled standard and Eigen headers shared by
# every C++ target (one PCH for the libraries, one for the executables), and unity builds of the
# libraries and services.
#
# Why: most translation units include Eigen/Core and the standard library, and the costliest part of
# compiling them is parsing those headers again and again (docs/building.md has the measurements).
include_guard(GLOBAL)
include(${CMAKE_CURRENT_LIST_DIR}/targets.cmake)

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
    # CCACHE_BASEDIR: paths inside the source tree (build/ included) are hashed relative to the
    # compile's folder, and CCACHE_NOHASHDIR: that folder itself is not hashed, so a clone at any
    # path reuses what another clone compiled (docs/testing.md, "What makes a clone's build miss
    # ccache"); without them every new clone folder misses every object. The price: the debug
    # information of a reused object names the folder of the clone that compiled it.
    set(teleop_ccache_env CCACHE_BASEDIR=${PROJECT_SOURCE_DIR} CCACHE_NOHASHDIR=1)
    set(CMAKE_CXX_COMPILER_LAUNCHER
        ${CMAKE_COMMAND} -E env CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime
        ${teleop_ccache_env} ${TELEOP_CCACHE_PROGRAM})
    set(CMAKE_C_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env ${teleop_ccache_env} ${TELEOP_CCACHE_PROGRAM})
  endif()
endif()

# Called once at the end of the top-level CMakeLists.txt, after teleop_install_package() (which makes
# the libraries position-independent): gives every C++ library the precompiled header of target
# teleop_pch_pic and every executable that of teleop_pch (REUSE_FROM: each is compiled once, not once
# per target) and, outside tests/, the unity build.
function(teleop_apply_build_speed)
  if(NOT TELEOP_USE_PCH)
    return()
  endif()
  set(headers
    <algorithm> <array> <chrono> <cmath> <cstdint> <functional> <map> <memory> <optional>
    <sstream> <stdexcept> <string> <string_view> <vector>
    <Eigen/Core>
    <nlohmann/json_fwd.hpp>)
  # The PCH is valid only where -fPIC/-fPIE are those it was compiled with (g++ silently parses the
  # headers instead): the libraries are position-independent (cmake/package.cmake), the executables
  # keep the compiler's default, so each kind gets its own PCH of the same headers.
  foreach(pch IN ITEMS teleop_pch teleop_pch_pic)
    add_library(${pch} OBJECT ${PROJECT_SOURCE_DIR}/cmake/pch.cpp)
    target_link_libraries(${pch} PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json)
    target_precompile_headers(${pch} PRIVATE ${headers})
  endforeach()
  set_target_properties(teleop_pch_pic PROPERTIES POSITION_INDEPENDENT_CODE ON)
  teleop_targets_under(${PROJECT_SOURCE_DIR} targets)
  foreach(target IN LISTS targets)
    get_target_property(type ${target} TYPE)
    if(NOT type MATCHES "^(STATIC_LIBRARY|SHARED_LIBRARY|MODULE_LIBRARY|OBJECT_LIBRARY|EXECUTABLE)$"
       OR target MATCHES "^teleop_pch(_pic)?$")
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
      get_target_property(pic ${target} POSITION_INDEPENDENT_CODE)
      if(pic)
        target_precompile_headers(${target} REUSE_FROM teleop_pch_pic)
      else()
        target_precompile_headers(${target} REUSE_FROM teleop_pch)
      endif()
      # The consumer needs Eigen's include path for the header text behind the PCH.
      target_link_libraries(${target} PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json)
    endif()
  endforeach()
endfunction()
