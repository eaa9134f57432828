# What every command-line program of the project shares: one exit-status convention, one
# --version, one way to report a usage error (cli/command_line.hpp).
configure_file(cli/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/cli/version.hpp @ONLY)
add_library(cubed_cli STATIC cli/command_line.cpp)
target_include_directories(cubed_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(cubed_cli PUBLIC CLI11::CLI11)
