# The shipped units must pass `systemd-analyze verify`, with ExecStart= pointing at the binaries
# this build made (verify checks that they exist), and the shipped configs must pass
# `cubed --check-config` (the unit's ExecStartPre runs exactly that).
add_test(NAME systemd_units_verify
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/verify_units.sh ${PROJECT_SOURCE_DIR}/systemd
          ${CMAKE_CURRENT_BINARY_DIR}/units $<TARGET_FILE_DIR:cubed>)
set_tests_properties(systemd_units_verify PROPERTIES TIMEOUT 60 LABELS "systemd")
foreach(cfg cubed sim)
  add_test(NAME config_check_${cfg}_toml COMMAND cubed --check-config ${PROJECT_SOURCE_DIR}/config/${cfg}.toml)
  set_tests_properties(config_check_${cfg}_toml PROPERTIES TIMEOUT 30 PASS_REGULAR_EXPRESSION ": ok")
endforeach()
# `cmake --install` of this build with --prefix /usr and /usr/local into scratch roots: the
# units name the installed binaries and /etc/cubed, `systemd-analyze verify --root` passes
# there, and a reinstall keeps the operator's configuration.
add_test(NAME systemd_install_test
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/install_roots)
set_tests_properties(systemd_install_test PROPERTIES TIMEOUT 120 LABELS "systemd")
# The real cubed as the shipped unit starts it (its user, capabilities, umask, scheduling) on
# the shipped cubed.toml with the fakes swapped in; cubestat as a member and a non-member of
# its group. Needs root to switch users (skipped otherwise). RUN_SERIAL: it runs SCHED_FIFO.
cubed_add_gtest(NAME systemd_run_as_unit_test SOURCES run_as_unit_test.cpp
                LIBS cubed::shm cubed_test_support nlohmann_json::nlohmann_json LABELS systemd TIMEOUT 120)
set_tests_properties(systemd_run_as_unit_test PROPERTIES RUN_SERIAL TRUE)
target_compile_definitions(systemd_run_as_unit_test PRIVATE CUBED_EXE="$<TARGET_FILE:cubed>"
                           CUBESTAT_EXE="$<TARGET_FILE:cubestat>")
add_dependencies(systemd_run_as_unit_test cubed cubestat)
# They start the project's binaries as child processes (label `spawns`, cmake/cubed_test.cmake).
cubed_tests_spawn(systemd_install_test systemd_run_as_unit_test)
