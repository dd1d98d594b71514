add_subdirectory(station)
add_subdirectory(plant)
add_subdirectory(controller)
add_subdirectory(launcher)
