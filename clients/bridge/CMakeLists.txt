# cube-bridge: cubed's state in Foxglove over the Foxglove WebSocket protocol (Boost.Beast,
# header-only, nlohmann-json). cubed_bridge is everything but main, so tests drive the same code.
add_library(cubed_bridge STATIC
  protocol.cpp
  session.cpp
  server.cpp
  bridge_config.cpp)
target_include_directories(cubed_bridge PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# cube_topics: what is served (clients/topics), the same messages cubestat --record writes.
target_link_libraries(cubed_bridge PUBLIC cubed::shm cubed_config cube_topics Boost::headers nlohmann_json::nlohmann_json
                      Threads::Threads)

add_executable(cube-bridge main.cpp)
target_link_libraries(cube-bridge PRIVATE cubed_bridge cubed_cli)
install(TARGETS cube-bridge RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
cubed_add_manpage(cube-bridge "serve cubed's state to Foxglove over WebSocket")
# The Foxglove layout (Layout -> Import from file) beside the README.
install(FILES ${PROJECT_SOURCE_DIR}/docs/foxglove-layout.json DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs)
