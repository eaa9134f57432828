# cube-bridge: its pieces (protocol_test) and its command line (cli_test).
cubed_add_gtest(NAME bridge_protocol_test SOURCES protocol_test.cpp LIBS cubed_bridge)
target_compile_definitions(bridge_protocol_test PRIVATE CUBED_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_test(NAME bridge_cli_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:cube-bridge>
         ${CUBED_CONFIG_DIR}/bridge.toml)
set_tests_properties(bridge_cli_test PROPERTIES TIMEOUT 30)
cubed_tests_spawn(bridge_cli_test)

