add_executable(teleop_linearize main.cpp)
target_link_libraries(teleop_linearize PRIVATE teleop_control CLI11::CLI11)
