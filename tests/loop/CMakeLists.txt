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

# A lost data-ready edge polled a quarter period late, the fake line's level kept high meanwhile.
cubed_add_gtest(NAME loop_lost_edge_test SOURCES lost_edge_test.cpp LIBS cubed_service cubed_test_support TIMEOUT 60)
