# Tests of the shared-memory state segment. Every test uses segment names with its pid.
cubed_add_gtest(NAME shm_latency_bins_test SOURCES latency_bins_test.cpp LIBS cubed::shm)
cubed_add_gtest(NAME shm_segment_test SOURCES segment_test.cpp LIBS cubed::shm GTest::gmock TIMEOUT 120)
cubed_add_gtest(NAME shm_torture_process_test SOURCES torture_process_test.cpp LIBS cubed::shm TIMEOUT 120)
cubed_add_gtest(NAME shm_torture_thread_test SOURCES torture_thread_test.cpp LIBS cubed::shm
                LABELS concurrency TIMEOUT 300)

# The installed package works for an outside build (find_package(cubed) + cubed::shm).
# Not in sanitizer builds: the consumer is built without -fsanitize and cannot link them.
if(CUBED_SANITIZER STREQUAL "")
  add_test(NAME shm_install_test COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${PROJECT_BINARY_DIR} -DCONSUMER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/install_consumer
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_test -DGENERATOR=${CMAKE_GENERATOR}
    -DTOOLCHAIN_FILE=${CMAKE_TOOLCHAIN_FILE}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/install_test.cmake)
  set_tests_properties(shm_install_test PROPERTIES TIMEOUT 300)
  # It builds an outside consumer (with this build's toolchain file) and runs it.
  cubed_tests_spawn(shm_install_test)
endif()

# The real-time side of a channel that a helper thread (re)opens.
cubed_add_gtest(NAME shm_channel_follower_test SOURCES channel_follower_test.cpp LIBS cubed::shm
                LABELS concurrency TIMEOUT 60)

# A late writer told from a lost one (its process: alive, stopped by a signal, killed, reaped).
cubed_add_gtest(NAME shm_writer_check_test SOURCES writer_check_test.cpp LIBS cubed::shm TIMEOUT 60)

# Hostile and broken neighbours: counter flips, a reader's lock, squatters (FIFO, link, another
# user's object), header ranges, names at NAME_MAX. Some switch users in a child (root only).
cubed_add_gtest(NAME shm_hostile_test SOURCES hostile_test.cpp LIBS cubed::shm GTest::gmock TIMEOUT 60)
target_include_directories(shm_hostile_test PRIVATE ${PROJECT_SOURCE_DIR}/shm/src)  # the writer's lock itself

# The readers' fuzz test, a few seconds (CUBED_FUZZ_SECONDS). Label `fuzz` puts it into the
# AddressSanitizer run of `make test` (target cubed_fuzz_tests, test preset `asan`).
cubed_add_gtest(NAME shm_fuzz_test SOURCES fuzz_test.cpp LIBS cubed::shm LABELS fuzz TIMEOUT 60)

# A counter left odd by a dead writer costs one read's budget, not one per read.
cubed_add_gtest(NAME shm_stuck_counter_test SOURCES stuck_counter_test.cpp LIBS cubed::shm TIMEOUT 60)

# Hand-corrupted ring slots: skipped and counted, the cursor never stalls or jumps on them.
cubed_add_gtest(NAME shm_ring_corrupt_test SOURCES ring_corrupt_test.cpp LIBS cubed::shm TIMEOUT 60)

# The monitors' one rule for a writer (live, late, gone, stopped, none) and the channel watch
# that follows a restarted writer (writer_view.hpp, channel_watch.hpp).
cubed_add_gtest(NAME shm_writer_view_test SOURCES writer_view_test.cpp LIBS cubed::shm TIMEOUT 60)
