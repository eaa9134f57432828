# MCAP recordings (clients/mcap, cubestat --record FILE.mcap) read back by Foxglove's own reader,
# @mcap/core from npm (with @mcap/nodejs, Foxglove's zstd and lz4 decompressors and Ajv for the
# JSON Schemas), installed into this build tree by the fixture mcap_npm_install.
find_program(CUBED_NODE_EXECUTABLE node)
if(NOT CUBED_NODE_EXECUTABLE)
  set(CUBED_NODE_EXECUTABLE /usr/bin/node)
endif()
add_test(NAME mcap_npm_install COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/npm_install.sh ${PROJECT_BINARY_DIR}/mcap_node)
set_tests_properties(mcap_npm_install PROPERTIES TIMEOUT 300 FIXTURES_SETUP mcap_node)
cubed_add_gtest(NAME mcap_record_test SOURCES mcap_record_test.cpp
                LIBS cubestat_test_support cubed_recording_input cube_topics nlohmann_json::nlohmann_json
                TIMEOUT 120)
add_dependencies(mcap_record_test cube-replay cubeid)
target_include_directories(mcap_record_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/cubestat)
target_compile_definitions(mcap_record_test PRIVATE CUBED_NODE="${CUBED_NODE_EXECUTABLE}"
                           CUBED_NODE_MODULES="${PROJECT_BINARY_DIR}/mcap_node/node_modules"
                           CUBED_MCAP_READ="${CMAKE_CURRENT_SOURCE_DIR}/mcap_read.js"
                           CUBE_REPLAY="$<TARGET_FILE:cube-replay>" CUBEID="$<TARGET_FILE:cubeid>"
                           CUBED_SIM_CONFIG="${CUBED_CONFIG_DIR}/sim.toml")
set_tests_properties(mcap_record_test PROPERTIES FIXTURES_REQUIRED mcap_node SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
cubed_tests_spawn(mcap_record_test)
