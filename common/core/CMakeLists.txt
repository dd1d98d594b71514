add_library(teleop_core INTERFACE)
target_include_directories(teleop_core INTERFACE ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(teleop_core INTERFACE Eigen3::Eigen)
