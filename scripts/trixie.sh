#!/bin/sh
# Runs a command in a Debian 13 "trixie" root, on this source tree, as on a trixie machine
# (Raspberry Pi OS since October 2025 is trixie): `scripts/trixie.sh make test`.
#
# The root is made once with Debian's mmdebstrap (amd64, with arm64 as a foreign architecture)
# in build/trixie/root and reused. Inside, the project's own make targets install what they
# need with scripts/install-deps.sh and install-cube-deps.sh, as on a new trixie machine (they
# do nothing when everything is there). The command runs under chroot in a private mount
# namespace (the mounts go when it ends): /proc with binfmt_misc, /sys, and /dev with /dev/pts
# from this machine, a fresh tmpfs on /dev/shm, the source tree at /src and build/trixie/tree
# over /src/build, so the trixie build trees never mix with this machine's. The host's CA
# bundle, resolver and npm settings are copied in, so the registries answer there as they do
# here. Needs root.
set -eu
cd "$(dirname "$0")/.."
src=$(pwd)
top=$src/build/trixie
root=$top/root
mirror=${CUBED_TRIXIE_MIRROR:-http://deb.debian.org/debian}

if [ "$(id -u)" -ne 0 ]; then
  echo "trixie: needs root (mmdebstrap, chroot and mounts); run: sudo $0 $*" >&2
  exit 1
fi
[ $# -gt 0 ] || set -- make test

if [ ! -x "$root/usr/bin/apt-get" ]; then
  command -v mmdebstrap >/dev/null 2>&1 || {
    echo "trixie: installing mmdebstrap" >&2
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends mmdebstrap >/dev/null
  }
  rm -rf "$root.new" && mkdir -p "$top"
  echo "trixie: making a trixie root in $root (mmdebstrap, $mirror)" >&2
  mmdebstrap --quiet --variant=apt --architectures=amd64,arm64 --include=ca-certificates,make \
    trixie "$root.new" "deb $mirror trixie main" "deb $mirror trixie-updates main" \
    "deb ${mirror%/debian}/debian-security trixie-security main"
  mv "$root.new" "$root"
fi
mkdir -p "$root/src" "$top/tree"

# What the registries need to answer as they do here.
cp /etc/resolv.conf "$root/etc/resolv.conf"
[ -f /etc/ssl/certs/ca-certificates.crt ] && mkdir -p "$root/usr/local/share/cubed-host" &&
  cp /etc/ssl/certs/ca-certificates.crt "$root/usr/local/share/cubed-host/ca-certificates.crt"
for f in /etc/npmrc /usr/etc/npmrc "${HOME:-/root}/.npmrc"; do
  [ -f "$f" ] && mkdir -p "$root$(dirname "$f")" && cp "$f" "$root$f"
done

# In the new mount namespace: mount, then chroot. Everything after `--` is the command.
exec unshare --mount --propagation private sh -eu -c '
  root=$1 src=$2 tree=$3; shift 3
  mount -t proc proc "$root/proc"
  # The kernel'"'"'s binfmt_misc handlers (qemu-user runs the arm64 test binaries through them).
  if [ -f /proc/sys/fs/binfmt_misc/status ]; then
    mount -t binfmt_misc binfmt_misc "$root/proc/sys/fs/binfmt_misc" 2>/dev/null || true
  fi
  mount --rbind /sys "$root/sys"
  mount --rbind /dev "$root/dev"
  mount -t tmpfs -o mode=1777 tmpfs "$root/dev/shm"
  mount --bind "$src" "$root/src"
  mount --bind "$tree" "$root/src/build"
  # The host bundle holds the CAs this network needs; Debian'"'"'s own is rebuilt by
  # update-ca-certificates, so the host one is pointed to rather than copied over it.
  ca=/usr/local/share/cubed-host/ca-certificates.crt
  [ -f "$root$ca" ] || ca=/etc/ssl/certs/ca-certificates.crt
  exec chroot "$root" /usr/bin/env -i PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin \
    HOME=/root LANG=C.UTF-8 TERM="${TERM:-dumb}" ${CI:+CI=$CI} \
    ${CUBED_PACKAGE_INSTALL_TEST:+CUBED_PACKAGE_INSTALL_TEST=$CUBED_PACKAGE_INSTALL_TEST} \
    SSL_CERT_FILE=$ca NODE_EXTRA_CA_CERTS=$ca CURL_CA_BUNDLE=$ca npm_config_cafile=$ca \
    sh -c "cd /src && exec \"\$@\"" sh "$@"
' sh "$root" "$src" "$top/tree" "$@"
