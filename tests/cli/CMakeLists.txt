# Every installed tool follows the same exit-status and --version conventions.
set(cli_tools cubed cube-sim cube-replay cubestat cubecal cubeid cube-balancer cube-balancer-lqr cube-bridge)
foreach(tool IN LISTS cli_tools)
  add_test(NAME cli_exit_codes_${tool}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/exit_codes.sh ${PROJECT_VERSION} $<TARGET_FILE:${tool}>)
endforeach()
foreach(sub IN ITEMS "cubecal;record" "cubecal;fit" "cubeid;fit")
  list(GET sub 0 tool)
  list(GET sub 1 command)
  add_test(NAME cli_exit_codes_${tool}_${command}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/exit_codes.sh ${PROJECT_VERSION} $<TARGET_FILE:${tool}> ${command})
endforeach()

add_test(NAME cli_bash_completion
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/completion_test.sh ${PROJECT_SOURCE_DIR}/common/completion/cubed.bash
                 $<TARGET_FILE_DIR:cubed> $<TARGET_FILE_DIR:cube-sim> $<TARGET_FILE_DIR:cubestat>
                 $<TARGET_FILE_DIR:cubecal> $<TARGET_FILE_DIR:cubeid> $<TARGET_FILE_DIR:cube-balancer>)

add_test(NAME cli_cubed_check_config_streams
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_config_streams.sh $<TARGET_FILE:cubed> ${CUBED_CONFIG_DIR}/sim.toml)
add_test(NAME cli_cubed_journal_priority COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/journal_priority.sh $<TARGET_FILE:cubed>)

get_property(cli_tests DIRECTORY PROPERTY TESTS)
cubed_tests_spawn(${cli_tests})
