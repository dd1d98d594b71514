# Shared unless TELEOP_SHARED_LIBS is off (the top-level CMakeLists.txt says why).
set(BUILD_SHARED_LIBS ${TELEOP_SHARED_LIBS})
# IDL types compiled by Cyclone's idlc into one static C library that services and tests link.
# idlc_generate() only makes an INTERFACE target whose generated teleop.c would be compiled again in
# every target that links it; wrapping the output in a static library compiles it once.
idlc_generate(TARGET teleop_idl_gen FILES ${CMAKE_CURRENT_SOURCE_DIR}/teleop.idl WARNINGS no-implicit-extensibility)
add_library(teleop_idl ${CMAKE_CURRENT_BINARY_DIR}/teleop.c)
target_include_directories(teleop_idl PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(teleop_idl PUBLIC CycloneDDS::ddsc)
# idlc_generate()'s own target is build-only (teleop_idl compiles its output): not exported.
set_target_properties(teleop_idl_gen PROPERTIES TELEOP_NOT_EXPORTED TRUE)
# Installed: the generated header beside the framework's headers (P/include/teleop/teleop.h, included
# as "teleop.h" as in the tree) and the IDL itself, for a lab's own tools in other languages.
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/teleop.h DESTINATION ${TELEOP_INSTALL_INCLUDEDIR})
install(FILES teleop.idl DESTINATION ${TELEOP_INSTALL_DATADIR}/idl)

# ROS 2's standard messages, in ROS 2's DDS form (ros2.idl), for the ROS 2 mode's mirrors of the
# operator-facing topics (docs/topics.md#ros-2-mode): a static C library of their own.
idlc_generate(TARGET teleop_ros2_idl_gen FILES ${CMAKE_CURRENT_SOURCE_DIR}/ros2.idl)
add_library(teleop_ros2_idl ${CMAKE_CURRENT_BINARY_DIR}/ros2.c)
target_include_directories(teleop_ros2_idl PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(teleop_ros2_idl PUBLIC CycloneDDS::ddsc)
set_target_properties(teleop_ros2_idl_gen PROPERTIES TELEOP_NOT_EXPORTED TRUE)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/ros2.h DESTINATION ${TELEOP_INSTALL_INCLUDEDIR})
install(FILES ros2.idl DESTINATION ${TELEOP_INSTALL_DATADIR}/idl)
