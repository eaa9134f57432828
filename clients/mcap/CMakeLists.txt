# cubed_mcap: an MCAP writer and reader (https://mcap.dev/spec), small and in one place: no
# Debian package provides one. Chunks compressed with Debian's libzstd or liblz4 (frame format),
# CRCs by zlib.
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
find_package(ZLIB REQUIRED)
add_library(cubed_mcap STATIC writer.cpp)
target_include_directories(cubed_mcap PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cubed_mcap PUBLIC fmt::fmt PRIVATE PkgConfig::ZSTD PkgConfig::LZ4 ZLIB::ZLIB)
target_sources(cubed_mcap PRIVATE reader.cpp)

# cubed_recording_input: a CSV or MCAP recording as the offline tools read it (the recorder's CSV
# rows, clients/cubestat/record_csv.hpp), for cube-replay, cubecal and cubeid.
add_library(cubed_recording_input STATIC recording_input.cpp)
target_include_directories(cubed_recording_input PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cubed_recording_input PUBLIC cubed_mcap PRIVATE cubestat_core cubed::shm nlohmann_json::nlohmann_json)
