#!/bin/sh
# Installs what building for the cube and packaging need, on top of install-deps.sh:
#   - the aarch64 cross toolchain and the :arm64 dev packages (Debian multiarch), and
#     qemu-user-static, which runs the aarch64 test binaries on this PC;
#   - lintian, which checks the .deb packages;
#   - mmdebstrap, which makes the trixie root that `make trixie` and `make packages` use.
# Called by `make cube`; does nothing when everything is present. As root it runs apt-get
# itself; otherwise it prints the lines to run.
set -eu

# Arch-independent headers (Eigen, CLI11, nlohmann-json) come from install-deps.sh.
PACKAGES="crossbuild-essential-arm64 qemu-user-static lintian file dpkg-dev help2man mmdebstrap \
  libgpiod-dev:arm64 libboost-dev:arm64 libtomlplusplus-dev:arm64 libfmt-dev:arm64 \
  libsystemd-dev:arm64 libgtest-dev:arm64 libgmock-dev:arm64 libzstd-dev:arm64 liblz4-dev:arm64 zlib1g-dev:arm64"

need_arch=0
dpkg --print-foreign-architectures | grep -qx arm64 || need_arch=1
missing=""
# Installed for the architecture asked for: "name:arch" for that arch, a bare name for this
# machine's (or "all"). A bare name with a foreign arch installed beside it lists both.
native=$(dpkg --print-architecture)
for p in $PACKAGES; do
  case $p in *:*) want=${p#*:} ;; *) want="$native|all" ;; esac
  dpkg-query -W -f='${Architecture} ${db:Status-Status}\n' "$p" 2>/dev/null | grep -Eqx "($want) installed" ||
    missing="$missing $p"
done
[ -z "$missing" ] && [ "$need_arch" -eq 0 ] && exit 0

if [ "$(id -u)" -ne 0 ]; then
  echo "install-cube-deps: missing Debian packages. Run:" >&2
  [ "$need_arch" -eq 1 ] && echo "  sudo dpkg --add-architecture arm64" >&2
  echo "  sudo apt-get update && sudo apt-get install$missing" >&2
  exit 1
fi
echo "install-cube-deps: installing:$missing" >&2
export DEBIAN_FRONTEND=noninteractive
[ "$need_arch" -eq 1 ] && dpkg --add-architecture arm64
apt-get update -qq
# shellcheck disable=SC2086
apt-get install -y -qq --no-install-recommends $missing >/dev/null
