# cubed_add_manpage(TARGET "one-line description"): TARGET.1 generated at build time by help2man
# from the program's own --help and --version (so the manual never disagrees with the program),
# installed to man1 compressed (gzip -9n, as Debian policy wants). In the arm64 cross build the program runs under the toolchain's emulator.
# -DCUBED_MANPAGES=OFF builds without them (a machine without help2man).
option(CUBED_MANPAGES "Generate and install manual pages (help2man)" ON)
if(CUBED_MANPAGES)
  find_program(CUBED_HELP2MAN help2man)
  if(NOT CUBED_HELP2MAN)
    message(FATAL_ERROR "help2man not found: apt-get install help2man (scripts/install-deps.sh), "
                        "or configure with -DCUBED_MANPAGES=OFF")
  endif()
endif()

function(cubed_add_manpage target description)
  if(NOT CUBED_MANPAGES)
    return()
  endif()
  set(page ${PROJECT_BINARY_DIR}/man/${target}.1)
  set(program $<TARGET_FILE:${target}>)
  if(CMAKE_CROSSCOMPILING_EMULATOR)
    # help2man runs one executable: a wrapper that starts the program under the emulator, named
    # like the program (help2man takes the name from it).
    list(JOIN CMAKE_CROSSCOMPILING_EMULATOR " " emulator)
    set(program ${PROJECT_BINARY_DIR}/man/run/${target})
    file(GENERATE OUTPUT ${program} CONTENT "#!/bin/sh\nexec ${emulator} $<TARGET_FILE:${target}> \"$@\"\n"
         FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
  endif()
  add_custom_command(
    OUTPUT ${page} ${page}.gz
    COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/man
    COMMAND ${CUBED_HELP2MAN} --no-info --section=1 "--name=${description}"
            "--source=cubed ${PROJECT_VERSION}" "--manual=cubed manual" --output=${page} ${program}
    COMMAND gzip -9nf -k ${page}
    DEPENDS ${target}
    COMMENT "Manual page ${target}(1)"
    VERBATIM)
  add_custom_target(${target}-manpage ALL DEPENDS ${page})
  install(FILES ${page}.gz DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
endfunction()
