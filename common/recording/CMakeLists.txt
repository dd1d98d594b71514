# teleop_recording: the MCAP writer of recorded traffic and its streaming reader (no DDS), zstd-compressed
# chunks with Debian's libzstd (libzstd-dev, found through pkg-config).
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
add_library(teleop_recording src/mcap_writer.cpp src/mcap_reader.cpp src/crc32.cpp)
target_include_directories(teleop_recording PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(teleop_recording PRIVATE PkgConfig::ZSTD)
