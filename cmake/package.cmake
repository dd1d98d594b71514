# The installed, exported package (docs/building.md, "Installed package"): `cmake --install build
# --prefix P` puts under P the libraries of common/ and idl/ with their headers, the executables of
# services/ and tools/, the IDL and teleopConfig.cmake, so another project builds against it with
# find_package(teleop X.Y REQUIRED) and the imported targets teleop::<library without teleop_>.
#
# Nothing here lists a library, a header or an executable: teleop_install_package() walks the targets
# (cmake/targets.cmake), so a new library in common/ is exported, and its folder's headers installed,
# without a line of its own.
include_guard(GLOBAL)
include(${CMAKE_CURRENT_LIST_DIR}/targets.cmake)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# The installed layout. common/ is the include root, in the tree and installed: "control/control_law.hpp"
# is common/control/control_law.hpp in the tree and P/include/teleop/control/control_law.hpp installed.
set(TELEOP_INCLUDE_ROOT ${PROJECT_SOURCE_DIR}/common)
set(TELEOP_INSTALL_INCLUDEDIR ${CMAKE_INSTALL_INCLUDEDIR}/teleop)
set(TELEOP_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/teleop)
set(TELEOP_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/teleop)

# find_package(<args> REQUIRED) for a dependency of the libraries, recorded so that teleopConfig.cmake
# finds the same package with the same arguments (find_dependency) for the consumer: the
# libraries' imported targets name it (a PUBLIC dependency, or a PRIVATE one as $<LINK_ONLY:...>).
macro(teleop_find_package)
  find_package(${ARGV} REQUIRED)
  string(JOIN " " _teleop_dependency ${ARGV})
  set_property(GLOBAL APPEND PROPERTY TELEOP_PACKAGE_DEPENDENCIES "find_dependency(${_teleop_dependency})")
endmacro()

# The build-tree include folders of `target` (the source or binary tree) become $<BUILD_INTERFACE:...>;
# the installed one is added by install(TARGETS ... INCLUDES DESTINATION). So a library states its
# include folder once, as a plain path, and the export still refuses no absolute source path.
function(teleop_relocate_include_dirs target)
  get_target_property(dirs ${target} INTERFACE_INCLUDE_DIRECTORIES)
  if(NOT dirs)
    return()
  endif()
  set(relocated "")
  foreach(dir IN LISTS dirs)
    if(dir MATCHES "^(${PROJECT_SOURCE_DIR}|${PROJECT_BINARY_DIR})(/|$)")
      set(dir "$<BUILD_INTERFACE:${dir}>")
    endif()
    list(APPEND relocated "${dir}")
  endforeach()
  set_target_properties(${target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${relocated}")
endfunction()

# Installs every header (*.hpp) below `dir` at the same path relative to TELEOP_INCLUDE_ROOT.
# Globbed with CONFIGURE_DEPENDS: a header added later is installed after the next build's re-glob.
function(teleop_install_headers dir)
  file(RELATIVE_PATH relative ${TELEOP_INCLUDE_ROOT} ${dir})
  file(GLOB_RECURSE headers CONFIGURE_DEPENDS RELATIVE ${dir} ${dir}/*.hpp)
  foreach(header IN LISTS headers)
    get_filename_component(subdir ${relative}/${header} DIRECTORY)
    install(FILES ${dir}/${header} DESTINATION ${TELEOP_INSTALL_INCLUDEDIR}/${subdir})
  endforeach()
endfunction()

# Called once at the end of the top-level CMakeLists.txt, before teleop_apply_build_speed().
#  - every library of the project is position-independent: the framework's are shared libraries
#    (TELEOP_SHARED_LIBS) that a plugin links; the services' and tests' static libraries too, so that
#    one precompiled header serves every library (cmake/build_speed.cmake);
#  - the libraries of common/ and idl/ (but those marked TELEOP_NOT_EXPORTED) are installed and
#    exported as teleop::<name without teleop_>, requiring C++20 of their consumers, with the headers
#    of their folders;
#  - the executables of services/ and tools/ go to P/bin, where the launcher and the host agent look
#    for the services (next to themselves, /proc/self/exe);
#  - teleopConfig.cmake (with the dependencies of teleop_find_package), its version file and the
#    targets file go to P/lib/cmake/teleop.
function(teleop_install_package)
  teleop_targets_under(${PROJECT_SOURCE_DIR} all_targets)
  foreach(target IN LISTS all_targets)
    get_target_property(type ${target} TYPE)
    if(type MATCHES "^(STATIC|SHARED|MODULE|OBJECT)_LIBRARY$")
      set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
    endif()
  endforeach()

  teleop_targets_under(${TELEOP_INCLUDE_ROOT} candidates)
  teleop_targets_under(${PROJECT_SOURCE_DIR}/idl idl_targets)
  list(APPEND candidates ${idl_targets})
  set(exported "")
  set(header_dirs "")
  foreach(target IN LISTS candidates)
    get_target_property(type ${target} TYPE)
    get_target_property(not_exported ${target} TELEOP_NOT_EXPORTED)
    if(NOT type MATCHES "^(STATIC|SHARED|INTERFACE)_LIBRARY$" OR not_exported)
      continue()
    endif()
    string(REGEX REPLACE "^teleop_" "" export_name ${target})
    set_target_properties(${target} PROPERTIES EXPORT_NAME ${export_name})
    teleop_relocate_include_dirs(${target})
    if(type STREQUAL "INTERFACE_LIBRARY")
      target_compile_features(${target} INTERFACE cxx_std_20)
    else()
      target_compile_features(${target} PUBLIC cxx_std_20)
    endif()
    list(APPEND exported ${target})
    get_target_property(dir ${target} SOURCE_DIR)
    if(dir MATCHES "^${TELEOP_INCLUDE_ROOT}/")
      list(APPEND header_dirs ${dir})
    endif()
  endforeach()
  install(TARGETS ${exported} EXPORT teleopTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          INCLUDES DESTINATION ${TELEOP_INSTALL_INCLUDEDIR})

  # A folder inside another library's folder (common/control/laws in common/control) is installed
  # with its parent's headers.
  list(REMOVE_DUPLICATES header_dirs)
  foreach(dir IN LISTS header_dirs)
    set(nested FALSE)
    foreach(other IN LISTS header_dirs)
      if(dir MATCHES "^${other}/")
        set(nested TRUE)
      endif()
    endforeach()
    if(NOT nested)
      teleop_install_headers(${dir})
    endif()
  endforeach()

  foreach(root IN ITEMS services tools)
    teleop_targets_under(${PROJECT_SOURCE_DIR}/${root} targets)
    foreach(target IN LISTS targets)
      get_target_property(type ${target} TYPE)
      if(type STREQUAL "EXECUTABLE")
        install(TARGETS ${target} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
      endif()
    endforeach()
  endforeach()

  install(EXPORT teleopTargets NAMESPACE teleop:: DESTINATION ${TELEOP_INSTALL_CMAKEDIR})
  get_property(dependencies GLOBAL PROPERTY TELEOP_PACKAGE_DEPENDENCIES)
  list(JOIN dependencies "\n" TELEOP_FIND_DEPENDENCIES)
  set(TELEOP_IDL_FILE ${TELEOP_INSTALL_DATADIR}/idl/teleop.idl)
  configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/teleopConfig.cmake.in
    ${PROJECT_BINARY_DIR}/package/teleopConfig.cmake
    INSTALL_DESTINATION ${TELEOP_INSTALL_CMAKEDIR}
    PATH_VARS TELEOP_IDL_FILE)
  # Before 1.0 a minor version may change the C++ API (docs/building.md): 0.1.x accepts a request
  # for 0.1 only, not for 0.2 (SameMajorVersion would let a 0.2 satisfy a project written for 0.1).
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/package/teleopConfigVersion.cmake
    VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
  install(FILES ${PROJECT_BINARY_DIR}/package/teleopConfig.cmake ${PROJECT_BINARY_DIR}/package/teleopConfigVersion.cmake
          DESTINATION ${TELEOP_INSTALL_CMAKEDIR})
endfunction()
