# cube-bridge: its pieces (protocol_test), and the whole against cubed on the simulated cube
# through Foxglove's own client library (end_to_end_test, Node + @foxglove/ws-protocol from npm,
# installed into this build tree by the fixture bridge_npm_install; skipped without them).
cubed_add_gtest(NAME bridge_protocol_test SOURCES protocol_test.cpp LIBS cubed_bridge)
target_compile_definitions(bridge_protocol_test PRIVATE CUBED_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The reading side on segments and channels the test writes (a writer killed in a child).
cubed_add_gtest(NAME bridge_source_test SOURCES source_test.cpp LIBS cubed_bridge TIMEOUT 30)
target_include_directories(bridge_source_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/cubestat)

add_test(NAME bridge_cli_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:cube-bridge>
         ${CUBED_CONFIG_DIR}/bridge.toml)
set_tests_properties(bridge_cli_test PROPERTIES TIMEOUT 30)
cubed_tests_spawn(bridge_cli_test)

if(TARGET cubed)
  find_program(CUBED_NODE_EXECUTABLE node)
  if(NOT CUBED_NODE_EXECUTABLE)
    set(CUBED_NODE_EXECUTABLE /usr/bin/node)
  endif()
  add_test(NAME bridge_npm_install COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/npm_install.sh ${PROJECT_BINARY_DIR})
  set_tests_properties(bridge_npm_install PROPERTIES TIMEOUT 300 FIXTURES_SETUP bridge_node)
  # A WebSocket client that misbehaves on purpose (floods, stops reading), for the bounds' tests;
  # cube-bridge and cubed run as children, waited for and stopped (bridge_process.hpp).
  add_library(bridge_test_support STATIC raw_ws_client.cpp bridge_process.cpp)
  target_include_directories(bridge_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests/cubestat)
  target_link_libraries(bridge_test_support PUBLIC cubestat_test_support GTest::gtest nlohmann_json::nlohmann_json)
  cubed_add_gtest(NAME bridge_end_to_end_test SOURCES end_to_end_test.cpp
                  LIBS cubestat_test_support bridge_test_support nlohmann_json::nlohmann_json TIMEOUT 180)
  target_include_directories(bridge_end_to_end_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/cubestat)
  target_compile_definitions(bridge_end_to_end_test PRIVATE
    CUBED_SERVICE_BINARY="$<TARGET_FILE:cubed>" CUBE_BRIDGE_BINARY="$<TARGET_FILE:cube-bridge>"
    CUBED_SIM_CONFIG="${CUBED_CONFIG_DIR}/sim.toml" CUBED_BRIDGE_CONFIG="${CUBED_CONFIG_DIR}/bridge.toml"
    CUBED_NODE="${CUBED_NODE_EXECUTABLE}" CUBED_FOXGLOVE_CLIENT="${CMAKE_CURRENT_SOURCE_DIR}/foxglove_client.js")
  add_dependencies(bridge_end_to_end_test cubed cube-bridge)
  # Each per-client bound alone, against the bridge without cubed (needs no Node).
  cubed_add_gtest(NAME bridge_client_bounds_test SOURCES client_bounds_test.cpp
                  LIBS cubestat_test_support bridge_test_support nlohmann_json::nlohmann_json TIMEOUT 60)
  target_include_directories(bridge_client_bounds_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/cubestat)
  target_compile_definitions(bridge_client_bounds_test PRIVATE CUBE_BRIDGE_BINARY="$<TARGET_FILE:cube-bridge>"
                             CUBED_BRIDGE_CONFIG="${CUBED_CONFIG_DIR}/bridge.toml")
  add_dependencies(bridge_client_bounds_test cube-bridge)
  cubed_tests_spawn(bridge_client_bounds_test)
  # The writers killed (-9) and restarted under a connected client: cube-balancer's controller
  # channel and cubed's state segment (real binaries; needs no Node).
  cubed_add_gtest(NAME bridge_writer_restart_test SOURCES writer_restart_test.cpp
                  LIBS cubestat_test_support bridge_test_support nlohmann_json::nlohmann_json TIMEOUT 120)
  target_compile_definitions(bridge_writer_restart_test PRIVATE
    CUBED_SERVICE_BINARY="$<TARGET_FILE:cubed>" CUBE_BRIDGE_BINARY="$<TARGET_FILE:cube-bridge>"
    CUBE_BALANCER_BINARY="$<TARGET_FILE:cube-balancer>" CUBED_SIM_CONFIG="${CUBED_CONFIG_DIR}/sim.toml"
    CUBED_BRIDGE_CONFIG="${CUBED_CONFIG_DIR}/bridge.toml" CUBED_BALANCER_CONFIG="${CUBED_CONFIG_DIR}/balancer.toml")
  target_include_directories(bridge_writer_restart_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/cubestat)
  add_dependencies(bridge_writer_restart_test cubed cube-bridge cube-balancer)
  # RUN_SERIAL: cube-balancer's cycle and cubed's loop run beside it in real time.
  set_tests_properties(bridge_writer_restart_test PROPERTIES RUN_SERIAL TRUE)
  cubed_tests_spawn(bridge_writer_restart_test)
  # Skipped (GTEST_SKIP) without Node or the packages: ctest shows it as not run.
  # RUN_SERIAL: its rates are measured, and cubed runs beside it.
  set_tests_properties(bridge_end_to_end_test PROPERTIES FIXTURES_REQUIRED bridge_node RUN_SERIAL TRUE
                       SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
  cubed_tests_spawn(bridge_end_to_end_test)
endif()
