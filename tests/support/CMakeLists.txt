# Header-only helpers several test directories share.
add_library(cubed_test_support INTERFACE)
target_include_directories(cubed_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
