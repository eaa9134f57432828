include(${PROJECT_SOURCE_DIR}/cmake/cubed_test.cmake)
include(${PROJECT_SOURCE_DIR}/cmake/add_subdirectories.cmake)
# Everything labelled `concurrency`; `make test` builds and runs it under TSan.
add_custom_target(cubed_concurrency_tests)
# Everything labelled `gpiod` (the libgpiod code on the API the build found): preset gpiod2.
add_custom_target(cubed_gpiod_tests)
# Everything labelled `fuzz` (the readers' fuzz test); `make test` builds and runs it under ASan.
add_custom_target(cubed_fuzz_tests)
# CUBED_TEST_SUITES: the tests/ directories to build and register (empty: all). Only the
# trixie arm64 run under qemu uses a subset (Makefile, test-arm64-subset; docs/testing.md).
set(CUBED_TEST_SUITES "" CACHE STRING "tests/ directories to build (a ;-list), empty for all")
foreach(suite IN LISTS CUBED_TEST_SUITES)
  if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${suite}/CMakeLists.txt)
    message(FATAL_ERROR "CUBED_TEST_SUITES: '${suite}' is not a directory of tests/ with a CMakeLists.txt")
  endif()
endforeach()
cubed_add_component_dirs(ONLY ${CUBED_TEST_SUITES})
