cubed_add_gtest(NAME replay_test SOURCES replay_test.cpp LIBS cubed_offline cubed_sim cubed_config TIMEOUT 120)
# The tools as a user runs them: cube-sim --config → cube-replay, exit statuses and messages.
cubed_add_gtest(NAME cube_replay_cli_test SOURCES cube_replay_cli_test.cpp LIBS cubed_logfmt cubed::shm cubed_test_support
                TIMEOUT 120)
add_dependencies(cube_replay_cli_test cube-replay cube-sim)
# They start the project's binaries as child processes (label `spawns`, cmake/cubed_test.cmake).
cubed_tests_spawn(cube_replay_cli_test)
