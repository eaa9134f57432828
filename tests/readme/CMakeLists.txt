# Every command of the README's sh blocks, run against this build: the project's tools for real
# on the simulated cube, the cube-only commands (sudo, systemctl, journalctl, apt) against fakes
# that check them (readme_commands_test.sh says how). Not in a cross build: the README's
# controller example is compiled with the host's c++ against the installed cubed::shm.
if(CMAKE_CROSSCOMPILING)
  return()
endif()
set(readme_tools cubed cubestat cubecal cubeid cube-balancer cube-balancer-lqr cube-bridge cube-sim cube-replay)
set(readme_tool_args)
foreach(tool IN LISTS readme_tools)
  list(APPEND readme_tool_args "${tool}=$<TARGET_FILE:${tool}>")
endforeach()
add_test(NAME readme_commands_test
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/readme_commands_test.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/work ${readme_tool_args})
set_tests_properties(readme_commands_test PROPERTIES TIMEOUT 300 LABELS "readme")
# It starts the project's binaries as child processes (label `spawns`, cmake/cubed_test.cmake).
cubed_tests_spawn(readme_commands_test)
# docs/safety.md's hazard table: every row's tests exist and run (safety_table_test.sh).
add_test(NAME safety_table_test
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/safety_table_test.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
set_tests_properties(safety_table_test PROPERTIES TIMEOUT 120 LABELS "readme")
