cmake_minimum_required(VERSION 3.25)
# CMake 3.30 removed its FindBoost module (trixie has 3.31, bookworm 3.25): Boost is found by its
# own BoostConfig.cmake, which both releases' Boost (1.74, 1.83) install.
if(POLICY CMP0167)
  cmake_policy(SET CMP0167 NEW)
endif()
project(cubed VERSION 0.1.0 DESCRIPTION "Real-time state estimation for a self-balancing cube" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Position-independent static libraries: the simulated cube's plug-in (sim/) links the same
# libraries as the service, into a shared object.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(CUBED_WERROR "Treat warnings as errors (CI turns this on)" OFF)
# The test toolchain (GoogleTest, Google Benchmark) is needed only with these on; a production
# build (`-DBUILD_TESTING=OFF`, the package presets) needs neither.
option(BUILD_TESTING "Build the test suite and the benchmarks" ON)
option(CUBED_BUILD_TESTS "Build the test suite" ${BUILD_TESTING})
option(CUBED_BUILD_BENCH "Build the benchmarks" ${BUILD_TESTING})
set(CUBED_SANITIZER "" CACHE STRING "Sanitizer build: '', 'address' (ASan+UBSan) or 'thread' (TSan)")

# Debian's multiarch library directory for every build, native or cross, whatever the prefix
# (GNUInstallDirs picks it by itself only for a native build with prefix /usr): the amd64
# packages come from the default tree, which the tests ran with the default prefix.
if(CMAKE_LIBRARY_ARCHITECTURE AND NOT CMAKE_INSTALL_LIBDIR)
  set(CMAKE_INSTALL_LIBDIR "lib/${CMAKE_LIBRARY_ARCHITECTURE}" CACHE PATH "object code libraries (multiarch)")
endif()
include(GNUInstallDirs)
include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/manpages.cmake)
# Install rules that name no component belong to the service's package (packaging/cpack.cmake);
# the client library's rules say `shm`.
set(CMAKE_INSTALL_DEFAULT_COMPONENT_NAME runtime)
include(CMakePackageConfigHelpers)

# --- Dependencies: all Debian bookworm packages (scripts/install-deps.sh), none vendored.
find_package(PkgConfig REQUIRED)
pkg_check_modules(GPIOD REQUIRED IMPORTED_TARGET libgpiod>=1.6)      # GPIO: data-ready edges, the balancer's lines (C API)
# libgpiod 2 (trixie; bookworm-backports through scripts/fetch-libgpiod2.sh and preset gpiod2)
# has a C API of its own: the sources that call libgpiod come as _v1.cpp and _v2.cpp.
if(GPIOD_VERSION VERSION_GREATER_EQUAL 2)
  set(CUBED_GPIOD_API 2)
else()
  set(CUBED_GPIOD_API 1)
endif()
message(STATUS "libgpiod ${GPIOD_VERSION}: the GPIO code uses the libgpiod ${CUBED_GPIOD_API} API")
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)        # sd_notify READY / WATCHDOG
find_package(Eigen3 3.3 REQUIRED NO_MODULE)   # least squares and small matrices (filters, calibration fit)
find_package(Boost 1.74 REQUIRED)             # Boost.Interprocess shared memory (header-only)
find_package(tomlplusplus 3 REQUIRED)         # configuration files
find_package(CLI11 REQUIRED)                  # command lines of every tool
find_package(nlohmann_json 3 REQUIRED)        # JSON output (cubestat --json, test reports)
find_package(fmt 9 REQUIRED)                  # formatting outside the real-time loop
find_package(Threads REQUIRED)

# --- Warnings and sanitizers apply to every target of the project.
add_compile_options(-Wall -Wextra -Wpedantic)
if(CUBED_WERROR)
  add_compile_options(-Werror)
endif()
if(CUBED_SANITIZER STREQUAL "address")
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
elseif(CUBED_SANITIZER STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
elseif(NOT CUBED_SANITIZER STREQUAL "")
  message(FATAL_ERROR "CUBED_SANITIZER must be '', 'address' or 'thread', not '${CUBED_SANITIZER}'")
endif()

# Where the shipped configuration files live in the source tree (tests and the demo use them).
set(CUBED_CONFIG_DIR "${CMAKE_CURRENT_SOURCE_DIR}/config")

add_subdirectory(common)
add_subdirectory(shm)
add_subdirectory(service)
add_subdirectory(sim)
add_subdirectory(offline)
add_subdirectory(clients)
if(CUBED_BUILD_BENCH)
  find_package(benchmark REQUIRED)            # Google Benchmark for bench/
  add_subdirectory(bench)
endif()
if(CUBED_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()

# --- Installation: binaries (each directory installs its own), the configuration, systemd
#     units, sysusers and udev files (systemd/: paths that follow the install's prefix; an
#     existing /etc/cubed/*.toml is never overwritten), and the cubed::shm client library as a
#     CMake package for controllers built elsewhere. balancer.toml ships for the simulator: on
#     the cube set [actuator] kind = "hardware" and the PWM and GPIO lines first.
install(FILES config/sim.toml DESTINATION ${CMAKE_INSTALL_DATADIR}/cubed OPTIONAL)
add_subdirectory(systemd)
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR} OPTIONAL)
# The README links to docs/: install them beside it, so the links hold on the cube.
file(GLOB CUBED_DOC_PAGES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/docs/*.md)
install(FILES ${CUBED_DOC_PAGES} DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs OPTIONAL)
# ... and to the balancer's hardware and safety manual and the segment's contract, which the
# README, balancer.toml and the tools' --help point to, at the same relative paths.
install(FILES clients/balancer/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR}/clients/balancer OPTIONAL)
install(FILES shm/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR}/shm OPTIONAL)

# The cubed::shm package (cubedConfig.cmake, exported targets) is installed by shm/CMakeLists.txt.

# Debian packages cubed and cubed-dev (cpack -G DEB; `make packages`).
include(packaging/cpack.cmake)
