# cubestat tests: the built binary run as a subprocess on segments the tests write.
add_library(cubestat_test_support STATIC subprocess.cpp)
target_compile_definitions(cubestat_test_support PUBLIC CUBESTAT_BINARY="$<TARGET_FILE:cubestat>")
target_link_libraries(cubestat_test_support PUBLIC cubed::shm util)
add_dependencies(cubestat_test_support cubestat)

cubed_add_gtest(NAME cubestat_golden_test SOURCES golden_test.cpp
                LIBS cubestat_test_support nlohmann_json::nlohmann_json)
cubed_add_gtest(NAME cubestat_exit_status_test SOURCES exit_status_test.cpp LIBS cubestat_test_support)
cubed_add_gtest(NAME cubestat_record_test SOURCES record_test.cpp LIBS cubestat_test_support cubed_logfmt TIMEOUT 120)
cubed_add_gtest(NAME cubestat_watch_test SOURCES watch_test.cpp LIBS cubestat_test_support)
cubed_add_gtest(NAME cubestat_json_test SOURCES json_test.cpp LIBS cubestat_test_support nlohmann_json::nlohmann_json)
cubed_add_gtest(NAME cubestat_discovery_test SOURCES discovery_test.cpp LIBS cubestat_test_support)
cubed_add_gtest(NAME cubestat_channels_test SOURCES channels_test.cpp
                LIBS cubestat_test_support nlohmann_json::nlohmann_json)
cubed_add_gtest(NAME cubestat_controller_restart_test SOURCES controller_restart_test.cpp
                LIBS cubestat_test_support nlohmann_json::nlohmann_json TIMEOUT 120)
cubed_add_gtest(NAME cubestat_core_test SOURCES core_test.cpp LIBS cubestat_core cubestat_test_support)

# Against the real service on the simulated cube (needs the `cubed` target of service/loop).
if(TARGET cubed)
  cubed_add_gtest(NAME cubestat_end_to_end_test SOURCES end_to_end_test.cpp
                  LIBS cubestat_test_support nlohmann_json::nlohmann_json TIMEOUT 120)
  target_compile_definitions(cubestat_end_to_end_test PRIVATE CUBED_SERVICE_BINARY="$<TARGET_FILE:cubed>"
                             CUBED_SIM_CONFIG="${CUBED_CONFIG_DIR}/sim.toml")
  add_dependencies(cubestat_end_to_end_test cubed)
  cubed_tests_spawn(cubestat_end_to_end_test)
endif()
# They start the project's binaries as child processes (label `spawns`, cmake/cubed_test.cmake).
cubed_tests_spawn(cubestat_golden_test cubestat_discovery_test cubestat_exit_status_test cubestat_record_test cubestat_watch_test cubestat_json_test
                  cubestat_channels_test cubestat_controller_restart_test)
