# A lab's own project against the installed package, outside the framework's build (tests/install):
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<prefix> -DTELEOP_VERSION_WANTED=<major.minor>
cmake_minimum_required(VERSION 3.25)
project(teleop_install_consumer LANGUAGES CXX)

# The version this project is written for: a lab writes it here (find_package(teleop 0.2 REQUIRED));
# the test passes the framework's own and, to see a refusal, 99.0.
set(TELEOP_VERSION_WANTED "" CACHE STRING "The teleop version asked of find_package")
find_package(teleop ${TELEOP_VERSION_WANTED} REQUIRED)
message(STATUS "teleop ${teleop_VERSION} from ${teleop_DIR}")

add_executable(omni_gravity omni_gravity.cpp)
target_link_libraries(omni_gravity PRIVATE teleop::robots teleop::control)
