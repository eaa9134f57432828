# What every command-line program of the project shares: one exit-status convention, one
# --version, one way to report a usage error (cli/command_line.hpp).
configure_file(cli/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/cli/version.hpp @ONLY)
add_library(cubed_cli STATIC cli/command_line.cpp cli/journal_priority.cpp)
target_include_directories(cubed_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(cubed_cli PUBLIC CLI11::CLI11 PRIVATE fmt::fmt)

# bash completion: one script for every tool, installed under each tool's name (bash-completion
# loads completions/COMMAND on first use).
foreach(tool IN ITEMS cubed cube-sim cube-replay cubestat cubecal cubeid cube-balancer cube-balancer-lqr cube-bridge)
  install(FILES completion/cubed.bash DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions RENAME ${tool})
endforeach()
