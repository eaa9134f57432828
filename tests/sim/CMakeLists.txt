cubed_add_gtest(NAME sim_plant_test SOURCES plant_test.cpp LIBS cubed_sim)
cubed_add_gtest(NAME sim_sensor_model_test SOURCES sensor_model_test.cpp LIBS cubed_sim)
cubed_add_gtest(NAME sim_cube_sim_test SOURCES cube_sim_test.cpp LIBS cubed_sim cubed_alloc_counter)
cubed_add_gtest(NAME sim_scenario_test SOURCES scenario_test.cpp LIBS cubed_sim)
cubed_add_gtest(NAME sim_cube_sim_cli_test SOURCES cube_sim_cli_test.cpp LIBS cubed_logfmt)
add_dependencies(sim_cube_sim_cli_test cube-sim)
target_compile_definitions(sim_cube_sim_cli_test PRIVATE CUBE_SIM_EXE="$<TARGET_FILE:cube-sim>")
# They start the project's binaries as child processes (label `spawns`, cmake/cubed_test.cmake).
cubed_tests_spawn(sim_cube_sim_cli_test)
