# cube_topics: cubed's topics (ids, names, JSON Schemas, payloads) and the reading side that
# turns the segment and the controller's channels into their messages. cube-bridge serves them
# live; cubestat --record writes the same messages to an MCAP file.
add_library(cube_topics STATIC topics.cpp segment_source.cpp)
target_include_directories(cube_topics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# cubestat_core: the controller's status, the counters' and liveness's names, as cubestat --json has them.
target_link_libraries(cube_topics PUBLIC cubed::shm cubestat_core nlohmann_json::nlohmann_json)
