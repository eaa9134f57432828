# Header-only helpers several test directories share.
add_library(cubed_test_support INTERFACE)
target_include_directories(cubed_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})

# Counts heap allocations of one chosen thread (replaces the executable's operator new and
# interposes malloc): the no-allocation tests of the loop, the estimator, the driver, the sim.
add_library(cubed_alloc_counter STATIC alloc_counter.cpp)
target_include_directories(cubed_alloc_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
