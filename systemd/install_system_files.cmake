# Run by `cmake --install` (install(SCRIPT) in systemd/CMakeLists.txt), so every path follows
# the prefix of this install (`--prefix`, `make install PREFIX=`), not the one the build was
# first configured with. Installs the files whose place depends on that prefix:
#   - the configuration: /etc/cubed for a system install (prefix /usr or /usr/local, where the
#     binaries' default /etc/cubed/cubed.toml looks), <prefix>/etc/cubed otherwise; a file that
#     is already there is an operator's (its calibration) and is never overwritten: the shipped
#     one goes beside it as <name>.new; the drop-in directory cubed.toml.d/ with its README;
#   - the systemd units, filled in with this install's paths, in <prefix>/lib/systemd/system;
#   - the sysusers files (the users cubed and cube-bridge) and the udev rules, in <prefix>/lib/{sysusers,udev}.
# DESTDIR (staging) applies to everything, as for every install() rule.
# Set by the caller: CUBED_SOURCE_DIR, CUBED_BINARY_DIR.

set(prefix "${CMAKE_INSTALL_PREFIX}")
if(prefix STREQUAL "/usr" OR prefix STREQUAL "/usr/local")
  set(confdir "/etc/cubed")
else()
  set(confdir "${prefix}/etc/cubed")
endif()
set(CUBED_BINDIR "${prefix}/bin")
set(CUBED_CONFDIR "${confdir}")
set(CUBED_DOCDIR "${prefix}/share/doc/cubed")

foreach(config cubed.toml balancer.toml bridge.toml)
  set(target "$ENV{DESTDIR}${confdir}/${config}")
  if(EXISTS "${target}")
    file(INSTALL DESTINATION "${confdir}" TYPE FILE FILES "${CUBED_SOURCE_DIR}/config/${config}"
         RENAME "${config}.new")
    message(STATUS "Kept: ${target} (yours); the shipped one is ${config}.new beside it")
  else()
    file(INSTALL DESTINATION "${confdir}" TYPE FILE FILES "${CUBED_SOURCE_DIR}/config/${config}")
  endif()
endforeach()

# The drop-in directory of cubed.toml (cubecal fit and cubeid fit write theirs there), with a
# README that says how it is read; the README does not end in .toml, so it is not configuration.
file(INSTALL DESTINATION "${confdir}/cubed.toml.d" TYPE FILE FILES "${CUBED_SOURCE_DIR}/config/cubed.toml.d/README")

foreach(unit cubed cube-balancer cube-bridge)
  set(filled "${CUBED_BINARY_DIR}/systemd/install/${unit}.service")
  configure_file("${CUBED_SOURCE_DIR}/systemd/${unit}.service.in" "${filled}" @ONLY)
  file(INSTALL DESTINATION "${prefix}/lib/systemd/system" TYPE FILE FILES "${filled}")
endforeach()
file(INSTALL DESTINATION "${prefix}/lib/sysusers.d" TYPE FILE
     FILES "${CUBED_SOURCE_DIR}/systemd/cubed.sysusers.conf" RENAME cubed.conf)
file(INSTALL DESTINATION "${prefix}/lib/sysusers.d" TYPE FILE
     FILES "${CUBED_SOURCE_DIR}/systemd/cube-bridge.sysusers.conf" RENAME cube-bridge.conf)
file(INSTALL DESTINATION "${prefix}/lib/udev/rules.d" TYPE FILE FILES "${CUBED_SOURCE_DIR}/systemd/60-cubed.rules")
