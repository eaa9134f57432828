# Cross build for the cube (Raspberry Pi, aarch64) on a Debian PC with multiarch: the
# compilers from crossbuild-essential-arm64 and the :arm64 dev packages, whose headers share
# /usr/include and whose libraries, CMake packages and .pc files live under
# /usr/lib/aarch64-linux-gnu (no separate sysroot). scripts/install-cube-deps.sh installs them.
# ctest runs the aarch64 test binaries through qemu-user (CMAKE_CROSSCOMPILING_EMULATOR);
# libc6:arm64 puts the dynamic loader at /lib/ld-linux-aarch64.so.1, where the binaries ask for it.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
# Makes find_package/find_library look in /usr/lib/aarch64-linux-gnu, never in the PC's own
# /usr/lib/x86_64-linux-gnu.
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64-static)
# pkg-config: the arm64 .pc files only (the arch-independent ones stay visible).
set(ENV{PKG_CONFIG_LIBDIR} "/usr/lib/aarch64-linux-gnu/pkgconfig:/usr/share/pkgconfig")
set(ENV{PKG_CONFIG_PATH} "")
# The Debian architecture of the packages CPack builds from this tree.
set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE arm64 CACHE STRING "Debian architecture of the packages")
# Debian's multiarch library directory, which GNUInstallDirs picks by itself only for native
# builds: the cubed-dev package puts libcubed_shm.a, the CMake package and cubed-shm.pc there.
set(CMAKE_INSTALL_LIBDIR "lib/${CMAKE_LIBRARY_ARCHITECTURE}" CACHE PATH "object code libraries (multiarch)")
