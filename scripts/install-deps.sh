#!/bin/sh
# Installs the Debian bookworm packages that cubed needs to build, test and demo.
# As root it runs apt-get itself; otherwise it prints the one line to run.
# Called by `make demo` and `make test`; does nothing when everything is present.
set -eu

# build, libraries, and the tools the tests and benchmarks use
PACKAGES="cmake ninja-build g++ pkg-config make \
  libgpiod-dev gpiod libeigen3-dev libboost-dev libtomlplusplus-dev \
  libcli11-dev nlohmann-json3-dev libfmt-dev libsystemd-dev libzstd-dev liblz4-dev zlib1g-dev \
  libgtest-dev libgmock-dev libbenchmark-dev \
  systemd rt-tests stress-ng strace help2man bash-completion nodejs"
# npm: its own Debian package, unless the nodejs installed already brings it (other builds of
# Node ship npm inside theirs, and the Debian npm would conflict with them).
command -v npm >/dev/null 2>&1 || PACKAGES="$PACKAGES npm"

missing=""
# Installed for the architecture asked for: "name:arch" for that arch, a bare name for this
# machine's (or "all"). A bare name with a foreign arch installed beside it lists both.
native=$(dpkg --print-architecture)
for p in $PACKAGES; do
  case $p in *:*) want=${p#*:} ;; *) want="$native|all" ;; esac
  dpkg-query -W -f='${Architecture} ${db:Status-Status}\n' "$p" 2>/dev/null | grep -Eqx "($want) installed" ||
    missing="$missing $p"
done
[ -z "$missing" ] && exit 0

if [ "$(id -u)" -eq 0 ]; then
  echo "install-deps: installing:$missing" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  # shellcheck disable=SC2086
  apt-get install -y -qq --no-install-recommends $missing >/dev/null
else
  echo "install-deps: missing Debian packages. Run:" >&2
  echo "  sudo apt-get install$missing" >&2
  exit 1
fi
