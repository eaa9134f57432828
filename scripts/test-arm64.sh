#!/bin/sh
# Runs the tests of the arm64 cross build (build/arm64) as aarch64 binaries under qemu-user.
# Called by `make test-arm64`, after the build.
#
# ctest starts each test binary through qemu-aarch64-static (CMAKE_CROSSCOMPILING_EMULATOR).
# A test that starts the project's binaries as child processes (label `spawns`: cubed under
# cubestat, the command-line tests, the install tests) needs the kernel to run an aarch64 ELF
# by itself, which is binfmt_misc's job: qemu-user-static ships the handler
# (/usr/lib/binfmt.d/qemu-aarch64.conf) and this script registers it when it is missing and it
# can (root). Otherwise those tests are left out, and it says so.
set -eu
cd "$(dirname "$0")/.."
build=build/arm64
binfmt=/proc/sys/fs/binfmt_misc

spawns_ok() {
  [ -f "$binfmt/qemu-aarch64" ] && grep -qx enabled "$binfmt/qemu-aarch64"
}
if ! spawns_ok && [ "$(id -u)" -eq 0 ] && [ -f /usr/lib/binfmt.d/qemu-aarch64.conf ]; then
  [ -f "$binfmt/register" ] || mount -t binfmt_misc binfmt_misc "$binfmt" 2>/dev/null || true
  if [ -w "$binfmt/register" ]; then
    cat /usr/lib/binfmt.d/qemu-aarch64.conf >"$binfmt/register" 2>/dev/null || true
    spawns_ok && echo "test-arm64: registered qemu-user-static's binfmt_misc handler for aarch64 ELF files"
  fi
fi

exclude=
if ! spawns_ok; then
  exclude="-LE ^spawns\$"
  names=$(ctest --test-dir "$build" -N -L '^spawns$' | sed -n 's/^ *Test *#[0-9]*: //p' | tr '\n' ' ')
  echo "test-arm64: not run: $names"
  echo "  because they start aarch64 child processes and the kernel has no binfmt_misc handler for"
  echo "  aarch64 here (as root: mount -t binfmt_misc binfmt_misc $binfmt &&"
  echo "  cat /usr/lib/binfmt.d/qemu-aarch64.conf > $binfmt/register; or: systemctl restart systemd-binfmt)"
fi
echo "test-arm64: $(ctest --test-dir "$build" -N $exclude | sed -n 's/^Total Tests: //p') tests as aarch64 binaries under qemu-user"
# shellcheck disable=SC2086
ctest --preset arm64 -j "$(nproc)" $exclude "$@"
