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

# --config defaults to /etc/cubed/...: without it, and without that file, a usage error naming it.
set(etc_cubed /etc/cubed/cubed.toml)
add_test(NAME cli_default_config_cubed COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/default_config.sh ${etc_cubed} $<TARGET_FILE:cubed>)
add_test(NAME cli_default_config_cube-replay COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/default_config.sh ${etc_cubed}
                 $<TARGET_FILE:cube-replay> --in raw.csv --out est.csv)
add_test(NAME cli_default_config_cubecal_fit COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/default_config.sh ${etc_cubed}
                 $<TARGET_FILE:cubecal> fit --pose=0:pose_0.csv)
add_test(NAME cli_default_config_cubeid_fit COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/default_config.sh ${etc_cubed}
                 $<TARGET_FILE:cubeid> fit --in ident.csv)
add_test(NAME cli_default_config_cube-balancer COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/default_config.sh
                 /etc/cubed/balancer.toml $<TARGET_FILE:cube-balancer>)
add_test(NAME cli_default_config_cube-bridge COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/default_config.sh
                 /etc/cubed/bridge.toml $<TARGET_FILE:cube-bridge>)

add_test(NAME cli_bash_completion
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/completion_test.sh ${PROJECT_SOURCE_DIR}/common/completion/cubed.bash
                 $<TARGET_FILE_DIR:cubed> $<TARGET_FILE_DIR:cube-sim> $<TARGET_FILE_DIR:cubestat>
                 $<TARGET_FILE_DIR:cubecal> $<TARGET_FILE_DIR:cubeid> $<TARGET_FILE_DIR:cube-balancer>)

add_test(NAME cli_cubed_check_config_streams
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_config_streams.sh $<TARGET_FILE:cubed> ${CUBED_CONFIG_DIR}/sim.toml)
add_test(NAME cli_cubed_journal_priority COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/journal_priority.sh $<TARGET_FILE:cubed>)

get_property(cli_tests DIRECTORY PROPERTY TESTS)
cubed_tests_spawn(${cli_tests})
