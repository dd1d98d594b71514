// Compiles the project's one precompiled header (cmake/build_speed.cmake); no code of its own.
