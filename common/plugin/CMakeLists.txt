# teleop_plugin: the plugin entry (plugin.hpp, what a lab's plugin defines) and its loader
# (loader.hpp: dlopen and the checks), below the scenario loader that reads `plugins:`.
add_library(teleop_plugin loader.cpp)
target_link_libraries(teleop_plugin PUBLIC teleop_core PRIVATE ${CMAKE_DL_LIBS})
