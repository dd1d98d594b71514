# teleop_dds: the thin RAII C++ layer over the Cyclone DDS C API. This is the only library that
# includes <dds/dds.h>; its public headers (dds/*.hpp) expose only the generated "teleop.h" types
# and plain C++.
add_library(teleop_dds STATIC
  src/error.cpp
  src/env.cpp
  src/qos_profiles.cpp
  src/qos_match.cpp
  src/entities.cpp
  src/wait.cpp
  src/link_impairment.cpp
)
target_include_directories(teleop_dds PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(teleop_dds PUBLIC teleop_idl CycloneDDS::ddsc)
set_target_properties(teleop_dds PROPERTIES POSITION_INDEPENDENT_CODE ON)
# Absolute path of the loopback-only Cyclone configuration, for launchers and tests.
target_compile_definitions(teleop_dds PUBLIC
  TELEOP_DEFAULT_CYCLONEDDS_CONFIG="${PROJECT_SOURCE_DIR}/deploy/cyclonedds/loopback.xml")
