cubed_add_gtest(NAME rt_setup_test SOURCES rt_setup_test.cpp LIBS cubed_rt)
cubed_add_gtest(NAME log_queue_test SOURCES log_queue_test.cpp LIBS cubed_rt LABELS concurrency TIMEOUT 300)
cubed_add_gtest(NAME jitter_test SOURCES jitter_test.cpp LIBS cubed_rt)
cubed_add_gtest(NAME rate_limit_test SOURCES rate_limit_test.cpp LIBS cubed_rt)
cubed_add_gtest(NAME rt_sd_watchdog_test SOURCES sd_watchdog_test.cpp LIBS cubed_rt LABELS systemd concurrency TIMEOUT 60)
# The real cubed in a cgroup without an RT budget, on a kernel with RT group scheduling (skipped
# without root or without it): the refusal's explanation, then the fix it gives.
add_test(NAME rt_group_sched_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/rt_group_sched.sh $<TARGET_FILE:cubed>
                                          ${PROJECT_SOURCE_DIR}/config/sim.toml)
set_tests_properties(rt_group_sched_test PROPERTIES TIMEOUT 60 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
cubed_tests_spawn(rt_group_sched_test)
