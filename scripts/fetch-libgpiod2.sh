#!/bin/sh
# Unpacks libgpiod 2.1 (Debian bookworm-backports: libgpiod-dev and its runtime libgpiod3) into
# build/deps/libgpiod2/root and writes build/deps/libgpiod2/pkgconfig/libgpiod.pc pointing
# there, so that `cmake --preset gpiod2` builds the libgpiod 2 backend while the system keeps
# bookworm's libgpiod 1.6. apt runs on a private configuration under build/deps/libgpiod2/apt:
# the system's sources, lists and cache are not touched. Silent when already done.
set -eu

repo=$(CDPATH='' cd -- "$(dirname -- "$0")/.." && pwd)
deps=$repo/build/deps/libgpiod2
root=$deps/root
pc=$deps/pkgconfig/libgpiod.pc
arch=$(dpkg --print-architecture)
multiarch=$(dpkg-architecture -a "$arch" -qDEB_HOST_MULTIARCH 2>/dev/null || echo "$arch-linux-gnu")

[ -f "$pc" ] && [ -e "$root/usr/lib/$multiarch/libgpiod.so.3" ] && exit 0

apt=$deps/apt
mkdir -p "$apt/lists/partial" "$apt/cache/archives/partial" "$apt/debs" "$deps/pkgconfig"
echo "deb [signed-by=/usr/share/keyrings/debian-archive-keyring.gpg] http://deb.debian.org/debian bookworm-backports main" \
  >"$apt/sources.list"
log=$apt/log
# Private sources, lists and cache; host architecture only (a multiarch machine would fetch
# every foreign index too); as root in a private directory apt's _apt sandbox cannot write.
apt_get() {
  apt-get -q \
    -o Dir::Etc::SourceList="$apt/sources.list" -o Dir::Etc::SourceParts=/dev/null \
    -o Dir::State::Lists="$apt/lists" -o Dir::Cache="$apt/cache" \
    -o APT::Architecture="$arch" -o APT::Architectures="$arch" \
    -o APT::Sandbox::User=root "$@" >>"$log" 2>&1 || {
    echo "fetch-libgpiod2: apt-get $* failed:" >&2
    cat "$log" >&2
    exit 1
  }
}

echo "fetch-libgpiod2: fetching libgpiod 2 from bookworm-backports into $deps" >&2
: >"$log"
apt_get update
(cd "$apt/debs" && rm -f ./*.deb && apt_get download libgpiod-dev/bookworm-backports libgpiod3/bookworm-backports)

rm -rf "$root"
mkdir -p "$root"
for deb in "$apt/debs"/*.deb; do dpkg-deb -x "$deb" "$root"; done

# The package's .pc says prefix=/usr; the same file with the prefix moved into the root (and
# any absolute /usr path with it).
src_pc=$root/usr/lib/$multiarch/pkgconfig/libgpiod.pc
[ -f "$src_pc" ] || { echo "fetch-libgpiod2: no libgpiod.pc in the unpacked packages" >&2; exit 1; }
sed -e "s|^prefix=.*|prefix=$root/usr|" -e "s|=/usr/|=$root/usr/|" "$src_pc" >"$pc.tmp"
mv "$pc.tmp" "$pc"
echo "fetch-libgpiod2: libgpiod $(PKG_CONFIG_PATH=$deps/pkgconfig pkg-config --modversion libgpiod) in $root" >&2
