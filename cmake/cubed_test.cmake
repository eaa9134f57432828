# cubed_add_gtest(NAME <name> SOURCES <src...> LIBS <lib...> [LABELS <label...>] [TIMEOUT <s>])
# One GoogleTest executable registered with CTest. Label `concurrency` puts it into the
# ThreadSanitizer run of `make test` (target cubed_concurrency_tests, test preset `tsan`); label
# `gpiod` into the tests of the libgpiod code (target cubed_gpiod_tests, test preset `gpiod2`);
# label `fuzz` into the AddressSanitizer run of `make test` (target cubed_fuzz_tests, preset `asan`).
# Under the arm64 cross build's emulator the tests are told so (CUBED_TEST_EMULATOR), for the
# few facts that belong to the emulator rather than to the code (qemu-user's own threads).
if(CMAKE_CROSSCOMPILING_EMULATOR)
  list(JOIN CMAKE_CROSSCOMPILING_EMULATOR " " emulator)
  set(CUBED_TEST_EMULATOR_ENV ";CUBED_TEST_EMULATOR=${emulator}")
endif()
function(cubed_add_gtest)
  cmake_parse_arguments(T "" "NAME;TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main Threads::Threads)
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 120)
  endif()
  add_test(NAME ${T_NAME} COMMAND ${T_NAME})
  set_tests_properties(${T_NAME} PROPERTIES TIMEOUT ${T_TIMEOUT} LABELS "${T_LABELS}"
    ENVIRONMENT "CUBED_SOURCE_DIR=${PROJECT_SOURCE_DIR};CUBED_BINARY_DIR=${PROJECT_BINARY_DIR}${CUBED_TEST_EMULATOR_ENV}")
  if("concurrency" IN_LIST T_LABELS)
    add_dependencies(cubed_concurrency_tests ${T_NAME})
  endif()
  if("gpiod" IN_LIST T_LABELS)
    add_dependencies(cubed_gpiod_tests ${T_NAME})
  endif()
  if("fuzz" IN_LIST T_LABELS)
    add_dependencies(cubed_fuzz_tests ${T_NAME})
  endif()
endfunction()

# cubed_tests_spawn(<test...>): these tests start the project's binaries (or a toolchain) as
# child processes. In the arm64 build under qemu-user that needs the kernel's binfmt_misc
# handler for aarch64 ELF files; scripts/test-arm64.sh registers it when it can and otherwise
# leaves these tests out (label `spawns`), saying why. Call it in the directory of the tests.
function(cubed_tests_spawn)
  set_property(TEST ${ARGN} APPEND PROPERTY LABELS spawns)
endfunction()
