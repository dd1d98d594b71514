# IDL types compiled by Cyclone's idlc into one C library that services and tests link.
idlc_generate(TARGET teleop_idl_gen FILES ${CMAKE_CURRENT_SOURCE_DIR}/teleop.idl WARNINGS no-implicit-extensibility)
add_library(teleop_idl INTERFACE)
target_link_libraries(teleop_idl INTERFACE teleop_idl_gen CycloneDDS::ddsc)
