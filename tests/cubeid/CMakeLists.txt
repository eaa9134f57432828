# cubeid tests: the identification on simulated experiments with known plant parameters
# (truth, noisy truth, the estimator's own phi/phi_ddot) and the tool end to end.
add_library(cubeid_test_support STATIC id_experiment.cpp)
target_link_libraries(cubeid_test_support PUBLIC cubed_sim cubed_logfmt)

cubed_add_gtest(NAME cubeid_test SOURCES cubeid_test.cpp
                LIBS cubeid_core cubeid_test_support cubed_config cubed_estimator cubed_pipeline cubed_offline TIMEOUT 300)
cubed_add_gtest(NAME cubeid_cli_test SOURCES cubeid_cli_test.cpp LIBS cubeid_test_support cubed_config cubed_test_support
                TIMEOUT 120)
add_dependencies(cubeid_cli_test cubeid)
# The model-based estimator mode against fused and baseline, with the drive inputs it needs.
cubed_add_gtest(NAME cubeid_model_mode_test SOURCES model_mode_test.cpp
                LIBS cubeid_test_support cubed_config cubed_estimator cubed_pipeline cubed_offline cubed_sim TIMEOUT 300)
# Its own executable: the allocation counter (tests/support) replaces the global allocator.
cubed_add_gtest(NAME cubeid_model_mode_no_alloc_test SOURCES model_mode_no_alloc_test.cpp
                LIBS cubeid_test_support cubed_estimator cubed_pipeline cubed_sim cubed_alloc_counter)
# The operator's chain with the real binaries: cubed + cube-balancer --identify + cubestat
# --record, cubeid fit, then cubed in model mode with the fitted table. Real time: alone.
include(${PROJECT_SOURCE_DIR}/bench/latency/probe.cmake)
cubed_add_gtest(NAME cubeid_operator_chain_test SOURCES operator_chain_test.cpp
                LIBS cubed_latency_probe cubed_logfmt cubed_config cubed_sim cubed_test_support cubed::shm TIMEOUT 300)
target_compile_definitions(cubeid_operator_chain_test PRIVATE CUBED_EXE="$<TARGET_FILE:cubed>"
                           CUBE_BALANCER_EXE="$<TARGET_FILE:cube-balancer>" CUBESTAT_EXE="$<TARGET_FILE:cubestat>"
                           CUBEID_EXE="$<TARGET_FILE:cubeid>")
add_dependencies(cubeid_operator_chain_test cubed cube-balancer cubestat cubeid)
set_tests_properties(cubeid_operator_chain_test PROPERTIES RUN_SERIAL TRUE)
# They start the project's binaries as child processes (label `spawns`, cmake/cubed_test.cmake).
cubed_tests_spawn(cubeid_cli_test cubeid_operator_chain_test)
