# Debian packages with CPack (`cpack -G DEB` in a build tree; `make packages` builds both
# architectures from the production presets, which have tests and benchmarks off):
#   cubed      the service and every tool, the configuration as conffiles (dpkg never
#              overwrites an operator's edited /etc/cubed/*.toml), the systemd units, the
#              sysusers and udev files; postinst creates the user and reloads udev and systemd,
#              and enables nothing (an operator enables cubed after bring-up, README).
#   cubed-dev  the cubed::shm client library for controllers: headers, static library, CMake
#              package with version file, pkg-config file.
# Included last from the top-level CMakeLists.txt, after every install() rule.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME cubed)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_VENDOR "the cubed developers")
# Each package's description below starts with its own synopsis line. CPackDeb prepends the
# summary to it unless the summary is CPack's default, which this is.
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${CMAKE_PROJECT_NAME} built using CMake")
set(CPACK_PACKAGE_CONTACT "cubed developers <cubed-dev@lists.example.org>")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_PACKAGE_DIRECTORY ${PROJECT_BINARY_DIR}/packages)

# One package per install component: `runtime` (everything not said otherwise) and `shm`.
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL runtime shm)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)              # <name>_<version>-<release>_<arch>.deb
# The Debian release the packages are for: the build machine's (a cross build's :arm64
# libraries are that release's too), from os-release(5) VERSION_ID, as backports name theirs:
# 1~deb12 on bookworm, 1~deb13 on trixie. Their Depends come from that release's libraries
# (dpkg-shlibdeps: libgpiod2 and libfmt9 on bookworm, libgpiod3 and libfmt10 on trixie), so
# each installs only there; 1~deb12 < 1~deb13, so a bookworm cube upgraded to trixie takes
# the trixie package. Without a VERSION_ID (testing, sid) the release is plain 1.
set(CUBED_DEB_SUITE "" CACHE STRING "Debian release tag of the packages (deb12, deb13); empty: this machine's")
set(CUBED_DEB_CODENAME unstable)  # the changelog's distribution
if(EXISTS /etc/os-release)
  file(STRINGS /etc/os-release _cubed_os_release REGEX "^VERSION_(ID|CODENAME)=")
  foreach(line IN LISTS _cubed_os_release)
    if(NOT CUBED_DEB_SUITE AND line MATCHES "^VERSION_ID=\"?([0-9]+)")
      set(CUBED_DEB_SUITE deb${CMAKE_MATCH_1})
    elseif(line MATCHES "^VERSION_CODENAME=\"?([a-z]+)")
      set(CUBED_DEB_CODENAME ${CMAKE_MATCH_1})
    endif()
  endforeach()
endif()
if(CUBED_DEB_SUITE)
  set(CPACK_DEBIAN_PACKAGE_RELEASE 1~${CUBED_DEB_SUITE})
else()
  set(CPACK_DEBIAN_PACKAGE_RELEASE 1)
endif()
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_HOMEPAGE "https://github.com/cubed-robotics/cubed")
# Control files 0644 and maintainer scripts 0755, whatever the checkout's umask (lintian checks).
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
# The Debian architecture: the cross toolchain sets arm64; a native build asks dpkg.
if(NOT CPACK_DEBIAN_PACKAGE_ARCHITECTURE)
  execute_process(COMMAND dpkg --print-architecture OUTPUT_VARIABLE CPACK_DEBIAN_PACKAGE_ARCHITECTURE
                  OUTPUT_STRIP_TRAILING_WHITESPACE)
endif()

set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME cubed)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SECTION misc)
# Library dependencies from the binaries themselves (dpkg-shlibdeps; for arm64 it reads the
# :arm64 libraries' shlibs files). systemd provides systemd-sysusers for the postinst.
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_DEPENDS "systemd")
set(CPACK_DEBIAN_RUNTIME_DESCRIPTION "real-time state estimation for a self-balancing cube
cubed reads two LSM9DS0 IMUs over I2C on every data-ready edge, estimates
the tilt angle, its rate and acceleration, and publishes them in POSIX
shared memory through a lock-free seqlock. The package holds the service,
its systemd units, the monitor cubestat, the controller cube-balancer, the
calibration and identification tools and the simulator. It enables no
service by itself.")
set(CPACK_DEBIAN_RUNTIME_PACKAGE_CONTROL_EXTRA
    ${PROJECT_SOURCE_DIR}/packaging/deb/conffiles
    ${PROJECT_SOURCE_DIR}/packaging/deb/postinst
    ${PROJECT_SOURCE_DIR}/packaging/deb/postrm)

set(CPACK_DEBIAN_SHM_PACKAGE_NAME cubed-dev)
set(CPACK_DEBIAN_SHM_PACKAGE_SECTION libdevel)
set(CPACK_DEBIAN_SHM_PACKAGE_ARCHITECTURE ${CPACK_DEBIAN_PACKAGE_ARCHITECTURE})
# The headers include Boost.Interprocess; the static library needs nothing else at run time.
set(CPACK_DEBIAN_SHM_PACKAGE_DEPENDS "libboost-dev (>= 1.74)")
set(CPACK_DEBIAN_SHM_DESCRIPTION "client library for the cubed state segment
Headers, static library, CMake package (find_package(cubed), target
cubed::shm) and pkg-config file (cubed-shm) for controllers and monitors
that read cubed's state from shared memory without system calls.")

# Debian policy 12.5/12.7: every package has copyright and changelog.Debian.gz in its own doc
# directory (gzip -9n: reproducible). The changelog's date is the commit's, not the build's.
set(CUBED_DEB_VERSION ${PROJECT_VERSION}-${CPACK_DEBIAN_PACKAGE_RELEASE})
execute_process(COMMAND git -C ${PROJECT_SOURCE_DIR} log -1 --format=%aD OUTPUT_VARIABLE CUBED_DEB_DATE
                OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT CUBED_DEB_DATE)
  set(CUBED_DEB_DATE "Thu, 01 Jan 2026 00:00:00 +0000")
endif()
foreach(doc IN ITEMS cubed cubed-dev)
  if(doc STREQUAL cubed)
    set(component runtime)
  else()
    set(component shm)
  endif()
  set(CPACK_PACKAGE_NAME_FOR_DOC ${doc})
  set(dir ${PROJECT_BINARY_DIR}/packaging/${doc})
  configure_file(${PROJECT_SOURCE_DIR}/packaging/deb/changelog.in ${dir}/changelog.Debian @ONLY)
  add_custom_command(OUTPUT ${dir}/changelog.Debian.gz
                     COMMAND gzip -9nf -k ${dir}/changelog.Debian
                     DEPENDS ${dir}/changelog.Debian VERBATIM)
  add_custom_target(deb_changelog_${component} ALL DEPENDS ${dir}/changelog.Debian.gz)
  install(FILES ${PROJECT_SOURCE_DIR}/packaging/deb/copyright ${dir}/changelog.Debian.gz
          DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/${doc} COMPONENT ${component})
endforeach()

include(CPack)
