# cubecal tests: the fit's pieces on synthetic data, the whole tool end to end on cube-sim
# poses with known chip errors, and `record` against a segment the test publishes.
add_library(cubecal_test_support STATIC rocking_log.cpp)
target_link_libraries(cubecal_test_support PUBLIC cubed_sim cubed_config cubed_logfmt)

cubed_add_gtest(NAME cubecal_fit_test SOURCES fit_test.cpp LIBS cubecal_core)
cubed_add_gtest(NAME cubecal_e2e_test SOURCES cubecal_e2e_test.cpp LIBS cubecal_core cubecal_test_support cubed_test_support
                TIMEOUT 300)
add_dependencies(cubecal_e2e_test cubecal cube-sim cube-replay)
cubed_add_gtest(NAME cubecal_record_test SOURCES record_test.cpp LIBS cubecal_core LABELS concurrency)
# They start the project's binaries as child processes (label `spawns`, cmake/cubed_test.cmake).
cubed_tests_spawn(cubecal_e2e_test)
