# The real-time loop's steady-state properties. Own executables: no_alloc replaces the global
# allocator; the syscall test runs the real `cubed` under strace.
cubed_add_gtest(NAME loop_no_alloc_test SOURCES no_alloc_test.cpp
                LIBS cubed_service cubed_test_support cubed_alloc_counter TIMEOUT 120)

cubed_add_gtest(NAME loop_syscall_test SOURCES syscall_test.cpp strace_counts.cpp LIBS cubed::shm TIMEOUT 120)
target_compile_definitions(loop_syscall_test PRIVATE CUBED_EXE="$<TARGET_FILE:cubed>"
                           CUBED_SOURCE_DIR_FALLBACK="${PROJECT_SOURCE_DIR}")
add_dependencies(loop_syscall_test cubed)
# They start the project's binaries as child processes (label `spawns`, cmake/cubed_test.cmake).
cubed_tests_spawn(loop_syscall_test)

# [service] watchdog: the real cubed against a socket standing in for systemd's.
cubed_add_gtest(NAME loop_watchdog_key_test SOURCES watchdog_key_test.cpp LIBS cubed_test_support TIMEOUT 60)
target_compile_definitions(loop_watchdog_key_test PRIVATE CUBED_EXE="$<TARGET_FILE:cubed>")
add_dependencies(loop_watchdog_key_test cubed cubed-sim-hardware)
cubed_tests_spawn(loop_watchdog_key_test)

# A lost data-ready edge polled a quarter period late, the fake line's level kept high meanwhile.
include(${PROJECT_SOURCE_DIR}/bench/latency/probe.cmake)
cubed_add_gtest(NAME loop_lost_edge_test SOURCES lost_edge_test.cpp LIBS cubed_service cubed_test_support
                cubed_latency_probe TIMEOUT 60)

# The production binaries contain no simulator; cube-sim (which does) is the check's control.
add_test(NAME loop_no_simulator_in_production_test
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/no_simulator.sh ${CMAKE_NM} $<TARGET_FILE:cubed-sim-hardware>
                 $<TARGET_FILE:cube-sim> $<TARGET_FILE:cubed> $<TARGET_FILE:cube-balancer> $<TARGET_FILE:cubestat>
                 $<TARGET_FILE:cube-bridge> $<TARGET_FILE:cubecal> $<TARGET_FILE:cubeid> $<TARGET_FILE:cube-replay>)
# These two run the loop in their own process: they load the simulated cube's plug-in by path.
foreach(t loop_no_alloc_test loop_lost_edge_test)
  target_compile_definitions(${t} PRIVATE CUBED_SIM_PLUGIN="$<TARGET_FILE:cubed-sim-hardware>")
  add_dependencies(${t} cubed-sim-hardware)
endforeach()

# cubed without the plug-in: the simulated cube refused naming it, the real cube unaffected.
add_test(NAME loop_missing_plugin_test
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/missing_plugin.sh $<TARGET_FILE:cubed> ${CUBED_CONFIG_DIR}/sim.toml
                 ${CUBED_CONFIG_DIR}/cubed.toml)
cubed_tests_spawn(loop_missing_plugin_test)

# The bus's SCL rate and per-transfer cost measured, the deadline learnt: the real cubed, read
# through cubestat. RUN_SERIAL: the measured figures are times on the wall clock.
cubed_add_gtest(NAME loop_bus_measured_test SOURCES bus_measured_test.cpp
                LIBS cubed_test_support nlohmann_json::nlohmann_json TIMEOUT 90)
target_compile_definitions(loop_bus_measured_test PRIVATE CUBED_EXE="$<TARGET_FILE:cubed>"
                           CUBESTAT_EXE="$<TARGET_FILE:cubestat>")
add_dependencies(loop_bus_measured_test cubed cubestat cubed-sim-hardware)
set_tests_properties(loop_bus_measured_test PROPERTIES RUN_SERIAL TRUE)
cubed_tests_spawn(loop_bus_measured_test)
