# Shared unless TELEOP_SHARED_LIBS is off (the top-level CMakeLists.txt says why).
set(BUILD_SHARED_LIBS ${TELEOP_SHARED_LIBS})

# teleop_idl_library(TARGET <lib> IDL <name> [WARNINGS ...]): <name>.idl compiled by Cyclone's idlc
# into library <lib> that services and tests link. idlc_generate() only makes an INTERFACE target
# whose generated <name>.c would be compiled again in every target that links it; wrapping the output
# in a library compiles it once. Installed: the generated header beside the framework's headers
# (P/include/teleop/<name>.h, included as "<name>.h" as in the tree) and the IDL itself, for a lab's
# own tools in other languages.
function(teleop_idl_library)
  cmake_parse_arguments(arg "" "TARGET;IDL" "WARNINGS" ${ARGN})
  if(arg_WARNINGS)
    idlc_generate(TARGET ${arg_TARGET}_gen FILES ${CMAKE_CURRENT_SOURCE_DIR}/${arg_IDL}.idl WARNINGS ${arg_WARNINGS})
  else()
    idlc_generate(TARGET ${arg_TARGET}_gen FILES ${CMAKE_CURRENT_SOURCE_DIR}/${arg_IDL}.idl)
  endif()
  add_library(${arg_TARGET} ${CMAKE_CURRENT_BINARY_DIR}/${arg_IDL}.c)
  target_include_directories(${arg_TARGET} PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
  target_link_libraries(${arg_TARGET} PUBLIC CycloneDDS::ddsc)
  # idlc_generate()'s own target is build-only (the library compiles its output): not exported.
  set_target_properties(${arg_TARGET}_gen PROPERTIES TELEOP_NOT_EXPORTED TRUE)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/${arg_IDL}.h DESTINATION ${TELEOP_INSTALL_INCLUDEDIR})
  install(FILES ${arg_IDL}.idl DESTINATION ${TELEOP_INSTALL_DATADIR}/idl)
endfunction()

# Our messages (teleop.idl, every struct @appendable: idlc must not pick an extensibility itself).
teleop_idl_library(TARGET teleop_idl IDL teleop WARNINGS no-implicit-extensibility)
# ROS 2's standard messages, in ROS 2's DDS form (ros2.idl), for the ROS 2 mode's mirrors of the
# operator-facing topics (docs/topics.md#ros-2-mode).
teleop_idl_library(TARGET teleop_ros2_idl IDL ros2)
