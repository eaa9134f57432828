# The latency test on the simulated cube; `ctest -L latency` runs it alone (~25 s: a nominal and a slowed run). RUN_SERIAL:
# `make test` runs ctest -j2, and a parallel test (some run SCHED_FIFO themselves) would take
# the CPU the timing bounds assume.
include(${PROJECT_SOURCE_DIR}/bench/latency/probe.cmake)
cubed_add_gtest(NAME latency_test SOURCES latency_test.cpp LIBS cubed_latency_probe cubed_rt nlohmann_json::nlohmann_json
                LABELS latency TIMEOUT 90)
set_tests_properties(latency_test PROPERTIES RUN_SERIAL TRUE)
target_compile_definitions(latency_test PRIVATE CUBED_EXE="$<TARGET_FILE:cubed>"
                           CUBED_SOURCE_DIR_FALLBACK="${PROJECT_SOURCE_DIR}"
                           CUBED_BINARY_DIR_FALLBACK="${PROJECT_BINARY_DIR}")
add_dependencies(latency_test cubed)
# They start the project's binaries as child processes (label `spawns`, cmake/cubed_test.cmake).
cubed_tests_spawn(latency_test)
