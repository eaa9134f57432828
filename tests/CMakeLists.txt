include(${PROJECT_SOURCE_DIR}/cmake/cubed_test.cmake)
include(${PROJECT_SOURCE_DIR}/cmake/add_subdirectories.cmake)
# Everything labelled `concurrency`; `make test` builds and runs it under TSan.
add_custom_target(cubed_concurrency_tests)
# Everything labelled `gpiod` (the libgpiod code on the API the build found): preset gpiod2.
add_custom_target(cubed_gpiod_tests)
# Everything labelled `fuzz` (the readers' fuzz test); `make test` builds and runs it under ASan.
add_custom_target(cubed_fuzz_tests)
cubed_add_component_dirs()
