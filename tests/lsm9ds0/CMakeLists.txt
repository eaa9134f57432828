cubed_add_gtest(NAME lsm9ds0_decode_test SOURCES decode_test.cpp LIBS cubed_lsm9ds0)
cubed_add_gtest(NAME lsm9ds0_fake_bus_test SOURCES fake_bus_test.cpp LIBS cubed_lsm9ds0 cubed_sim)
cubed_add_gtest(NAME lsm9ds0_driver_test SOURCES startup_test.cpp burst_test.cpp reverify_test.cpp adapter_profile_test.cpp
                partial_transfer_test.cpp
                LIBS cubed_lsm9ds0 cubed_sim)
# Own executable: the allocation counter (tests/support) replaces the global allocator.
cubed_add_gtest(NAME lsm9ds0_no_allocation_test SOURCES no_allocation_test.cpp LIBS cubed_lsm9ds0 cubed_sim cubed_alloc_counter)
# RUN_SERIAL: it keeps real time in an ordinary thread (a 1.28 ms burst every 5 ms); beside the
# closed-loop tests' SCHED_FIFO processes under ctest -j2 it was once starved into failing.
cubed_add_gtest(NAME lsm9ds0_realtime_loop_test SOURCES realtime_loop_test.cpp LIBS cubed_lsm9ds0 cubed_sim TIMEOUT 60)
set_tests_properties(lsm9ds0_realtime_loop_test PROPERTIES RUN_SERIAL TRUE)
# The bus measured from the burst's own transfer times, against the fake's rate and cost. RUN_SERIAL:
# it times busy-waits on the wall clock, which a parallel test's load would stretch.
cubed_add_gtest(NAME lsm9ds0_bus_meter_test SOURCES bus_meter_test.cpp LIBS cubed_lsm9ds0 cubed_sim TIMEOUT 60)
set_tests_properties(lsm9ds0_bus_meter_test PROPERTIES RUN_SERIAL TRUE)
