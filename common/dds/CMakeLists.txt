# The Cyclone configuration default (CYCLONEDDS_URI) without the DDS library itself, so the
# DDS-free launcher core uses the same default as the services.
add_library(teleop_dds_env src/env.cpp)
target_include_directories(teleop_dds_env PUBLIC ${PROJECT_SOURCE_DIR}/common)
# The loopback-only Cyclone configuration: the repository's for the build tree; installed, a copy
# under P/share/teleop, found from the executable's folder (P/bin), so an installed tree needs no
# source tree (dds/env.hpp).
set(loopback_config ${PROJECT_SOURCE_DIR}/deploy/cyclonedds/loopback.xml)
install(FILES ${loopback_config} DESTINATION ${TELEOP_INSTALL_DATADIR}/cyclonedds)
get_filename_component(loopback_name ${loopback_config} NAME)
file(RELATIVE_PATH installed_loopback_config /${CMAKE_INSTALL_BINDIR} /${TELEOP_INSTALL_DATADIR}/cyclonedds/${loopback_name})
target_compile_definitions(teleop_dds_env PRIVATE
  TELEOP_DEFAULT_CYCLONEDDS_CONFIG="${loopback_config}"
  TELEOP_INSTALLED_CYCLONEDDS_CONFIG="${installed_loopback_config}")
target_link_libraries(teleop_dds_env PRIVATE teleop_process)  # process::own_bin_dir()

# The plain-C++ part of the DDS layer: QoS profiles, overrides and their matching rule, link
# impairment. Configuration, control and analysis need these types but not Cyclone, so they link
# this and never carry the middleware (its headers include no Cyclone header).
add_library(teleop_dds_policies
  src/qos_profiles.cpp
  src/qos_match.cpp
  src/link_impairment.cpp
  src/writer_identity.cpp
)
target_include_directories(teleop_dds_policies PUBLIC ${PROJECT_SOURCE_DIR}/common)

# teleop_dds: the thin RAII C++ layer over the Cyclone DDS C API. This is the only library that
# includes <dds/dds.h>; its public headers (dds/*.hpp) expose only the generated "teleop.h" types
# and plain C++.
add_library(teleop_dds
  src/error.cpp
  src/qos_cyclone.cpp
  src/entities.cpp
  src/wait.cpp
  src/data_signal.cpp
  src/serialized_size.cpp
  src/dynamic_reader.cpp
  src/foreign_reader.cpp
)
target_include_directories(teleop_dds PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(teleop_dds PUBLIC teleop_dds_policies teleop_dds_env teleop_dds_types teleop_idl CycloneDDS::ddsc)

# Every topic type of the IDL as data (dds/topic_types.hpp), generated from idl/teleop.idl at build
# time: the tools that handle any topic (teleop topic echo, the recorder) and nothing on a 1 kHz path.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(topic_types_generated ${CMAKE_CURRENT_BINARY_DIR}/topic_types_generated.cpp)
add_custom_command(OUTPUT ${topic_types_generated}
  COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/tools/idl_codegen/idl_types.py
          ${PROJECT_SOURCE_DIR}/idl/teleop.idl ${topic_types_generated}
  DEPENDS ${PROJECT_SOURCE_DIR}/idl/teleop.idl ${PROJECT_SOURCE_DIR}/tools/idl_codegen/idl_types.py
  COMMENT "Generating the topic-type table from idl/teleop.idl")
add_library(teleop_dds_types src/topic_types.cpp src/decode_serialized.cpp ${topic_types_generated})
target_include_directories(teleop_dds_types PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(teleop_dds_types PUBLIC nlohmann_json::nlohmann_json PRIVATE teleop_idl CycloneDDS::ddsc)

# Serialized samples of any topic type and the discovery of a domain's writers (dds/raw_reader.hpp):
# the traffic recorder's side of the DDS layer; no service's 1 kHz path links it.
add_library(teleop_dds_raw src/raw_reader.cpp)
target_link_libraries(teleop_dds_raw PUBLIC teleop_dds teleop_dds_types PRIVATE CycloneDDS::ddsc)
