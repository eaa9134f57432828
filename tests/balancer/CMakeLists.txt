# cube-balancer: safety logic against a test-written segment, closed loop on the simulated
# cube (the plant and the simulated motor driver cubed runs), the shipped gains vs the LQR design.
cubed_add_gtest(NAME balancer_safety_test SOURCES safety_test.cpp LIBS cubed_balancer cubed_sim TIMEOUT 60)
include(${PROJECT_SOURCE_DIR}/bench/latency/probe.cmake)
cubed_add_gtest(NAME balancer_closed_loop_test SOURCES closed_loop_test.cpp LIBS cubed_balancer cubed_sim
                cubed_latency_probe TIMEOUT 120)
# Real time against the wall clock at SCHED_FIFO: alone, so that other tests neither disturb it
# nor are disturbed by it (the latency test is serial for the same reason).
set_tests_properties(balancer_closed_loop_test PROPERTIES RUN_SERIAL TRUE)
cubed_add_gtest(NAME balancer_gains_test SOURCES gains_test.cpp LIBS cubed_balancer cubed_sim TIMEOUT 60)
cubed_add_gtest(NAME balancer_dropins_test SOURCES dropins_test.cpp LIBS cubed_balancer)
cubed_add_gtest(NAME balancer_hardware_actuator_test SOURCES hardware_actuator_test.cpp LIBS cubed_balancer
                LABELS gpiod TIMEOUT 30)
# GpioOutput's own sources against the double of the libgpiod API the build found (tests/hw).
cubed_add_gtest(NAME balancer_gpio_output_test SOURCES gpio_output_test.cpp ${CUBED_GPIO_OUTPUT_SOURCES}
                LIBS cubed_gpiod_double fmt::fmt LABELS gpiod TIMEOUT 30)
target_include_directories(balancer_gpio_output_test PRIVATE ${PROJECT_SOURCE_DIR}/clients/balancer)
cubed_add_gtest(NAME balancer_channel_test SOURCES channel_test.cpp LIBS cubed::shm LABELS concurrency TIMEOUT 60)
cubed_add_gtest(NAME balancer_binaries_test SOURCES binaries_test.cpp LIBS cubed::shm TIMEOUT 60)
target_compile_definitions(balancer_binaries_test PRIVATE CUBE_BALANCER_EXE="$<TARGET_FILE:cube-balancer>"
                           CUBED_EXE="$<TARGET_FILE:cubed>" CUBE_BRIDGE_EXE="$<TARGET_FILE:cube-bridge>")
add_dependencies(balancer_binaries_test cube-balancer cubed cube-bridge)
# The operator's commands: a stop wins over a start, a fault cancels a waiting start (the
# loop on a test-written segment).
cubed_add_gtest(NAME balancer_operator_test SOURCES operator_test.cpp LIBS cubed_balancer cubed_sim TIMEOUT 60)
# ... and with the real binaries, signals in an operator's order; SIGHUP, mlockall, --wait-s.
cubed_add_gtest(NAME balancer_operator_binaries_test SOURCES operator_binaries_test.cpp LIBS cubed::shm TIMEOUT 120)
target_compile_definitions(balancer_operator_binaries_test PRIVATE CUBE_BALANCER_EXE="$<TARGET_FILE:cube-balancer>"
                           CUBED_EXE="$<TARGET_FILE:cubed>")
add_dependencies(balancer_operator_binaries_test cube-balancer cubed)
cubed_tests_spawn(balancer_operator_binaries_test)
# make demo's chain end to end: the real cubed and the real cube-balancer.
cubed_add_gtest(NAME balancer_jump_up_test SOURCES jump_up_test.cpp LIBS cubed_latency_probe cubed::shm TIMEOUT 90)
target_compile_definitions(balancer_jump_up_test PRIVATE CUBE_BALANCER_EXE="$<TARGET_FILE:cube-balancer>"
                           CUBED_EXE="$<TARGET_FILE:cubed>")
add_dependencies(balancer_jump_up_test cube-balancer cubed)
set_tests_properties(balancer_jump_up_test PROPERTIES RUN_SERIAL TRUE)
# 1 % of the data-ready edges lost, 60 s of balancing: the real binaries, alone.
cubed_add_gtest(NAME balancer_dropped_edges_test SOURCES dropped_edges_test.cpp LIBS cubed_latency_probe cubed::shm
                TIMEOUT 300)
target_compile_definitions(balancer_dropped_edges_test PRIVATE CUBE_BALANCER_EXE="$<TARGET_FILE:cube-balancer>"
                           CUBED_EXE="$<TARGET_FILE:cubed>")
add_dependencies(balancer_dropped_edges_test cube-balancer cubed)
set_tests_properties(balancer_dropped_edges_test PROPERTIES RUN_SERIAL TRUE)
# The identification experiment: its logic and the [identify] loader on a synthetic clock.
cubed_add_gtest(NAME balancer_excitation_test SOURCES excitation_test.cpp LIBS cubed_balancer TIMEOUT 30)
# ... and closed around the simulated cube in real time, fitted with cubeid's own fit: alone.
cubed_add_gtest(NAME balancer_identify_test SOURCES identify_test.cpp LIBS cubed_balancer cubed_sim cubeid_core TIMEOUT 90)
set_tests_properties(balancer_identify_test PROPERTIES RUN_SERIAL TRUE)
# They start the project's binaries as child processes (label `spawns`, cmake/cubed_test.cmake).
cubed_tests_spawn(balancer_binaries_test balancer_jump_up_test balancer_dropped_edges_test)
# The hardware actuator and the safe-off over a fake sysfs tree and the libgpiod double whose
# pins outlive a killed child: kill -9 of the balancer, then the safe-off (tests/hw).
# The safe-off command reads its config leniently (balancer_config.cpp).
cubed_add_gtest(NAME balancer_safe_off_test SOURCES safe_off_test.cpp ${CUBED_BALANCER_HW_SOURCES}
                ${PROJECT_SOURCE_DIR}/clients/balancer/balancer_config.cpp
                LIBS cubed_gpiod_double cubed_config cubed::shm Eigen3::Eigen fmt::fmt LABELS gpiod TIMEOUT 30)
target_include_directories(balancer_safe_off_test PRIVATE ${PROJECT_SOURCE_DIR}/clients/balancer
                           ${PROJECT_SOURCE_DIR}/service)
# `cube-balancer --safe-off`, the shipped binary, after an operator's bad edit of its config.
cubed_add_gtest(NAME balancer_safe_off_binary_test SOURCES safe_off_binary_test.cpp TIMEOUT 30)
target_compile_definitions(balancer_safe_off_binary_test PRIVATE CUBE_BALANCER_EXE="$<TARGET_FILE:cube-balancer>")
add_dependencies(balancer_safe_off_binary_test cube-balancer)
cubed_tests_spawn(balancer_safe_off_binary_test)
# cube-balancer-lqr, the shipped binary: --model, --write, and its refusals.
cubed_add_gtest(NAME balancer_lqr_cli_test SOURCES lqr_cli_test.cpp LIBS cubed_balancer cubed_test_support TIMEOUT 60)
target_compile_definitions(balancer_lqr_cli_test PRIVATE CUBE_BALANCER_LQR_EXE="$<TARGET_FILE:cube-balancer-lqr>"
                           CUBE_BALANCER_EXE="$<TARGET_FILE:cube-balancer>")
add_dependencies(balancer_lqr_cli_test cube-balancer-lqr cube-balancer)
cubed_tests_spawn(balancer_lqr_cli_test)
