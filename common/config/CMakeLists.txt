add_library(teleop_config scenario.cpp)
target_link_libraries(teleop_config PUBLIC teleop_core PRIVATE yaml-cpp)
