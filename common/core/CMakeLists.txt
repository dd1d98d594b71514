add_library(teleop_core INTERFACE)
target_include_directories(teleop_core INTERFACE ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(teleop_core INTERFACE Eigen3::Eigen)
# teleop_version.hpp: the version and IDL identity (cmake/teleop_version.hpp.in), rewritten only when
# they change.
configure_file(${PROJECT_SOURCE_DIR}/cmake/teleop_version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/teleop_version.hpp @ONLY)
target_include_directories(teleop_core INTERFACE ${CMAKE_CURRENT_BINARY_DIR}/generated)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/generated/teleop_version.hpp DESTINATION ${TELEOP_INSTALL_INCLUDEDIR})
