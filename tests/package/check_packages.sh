#!/bin/sh
# check_packages.sh DEB_DIR ARCH WORK_DIR: the Debian packages cubed and cubed-dev built for ARCH
# (amd64, arm64) as an operator and a controller author receive them:
#   - dpkg-deb -c: every expected file at its path, nothing under /usr/local, no test binaries;
#   - the control fields (architecture, dependencies) and conffiles (both configurations);
#   - lintian: no errors (warnings and infos are printed);
#   - unpacked with dpkg -x into a scratch root: the units pass systemd-analyze verify there;
#   - an outside controller builds against cubed-dev with find_package(cubed) and with
#     pkg-config, and runs (under qemu-user for arm64);
#   - with CUBED_PACKAGE_INSTALL_TEST=1 (CI, root, amd64 only: it changes the system): dpkg -i
#     creates the user and enables nothing, a reinstall keeps an edited conffile, purge removes.
set -eu
debs=$(cd "$1" && pwd) arch=$2 work=$3
src=$(cd "$(dirname "$0")/../.." && pwd)
fail() { echo "FAIL ($arch): $*" >&2; exit 1; }
say() { echo "check-packages ($arch): $*"; }

case $arch in
  amd64) triplet=x86_64-linux-gnu cxx=g++ run= ;;
  arm64) triplet=aarch64-linux-gnu cxx=aarch64-linux-gnu-g++ run=qemu-aarch64-static ;;
  *) fail "unknown architecture '$arch' (amd64 or arm64)" ;;
esac
version=$(sed -n 's/^project(cubed VERSION \([0-9.]*\).*/\1/p' "$src/CMakeLists.txt")
# Packages are built for the release of the machine that builds them (packaging/cpack.cmake),
# which is the one checking them: 1~deb12 and libgpiod2/libfmt9 on bookworm, 1~deb13 and
# libgpiod3/libfmt10 on trixie.
version_id=$(. /etc/os-release && echo "${VERSION_ID:-}")
case ${version_id%%.*} in
  12) release=1~deb12 suite_libs="libgpiod2 libfmt9" ;;
  13) release=1~deb13 suite_libs="libgpiod3 libfmt10" ;;
  '') release=1 suite_libs= ;;
  *) release=1~deb${version_id%%.*} suite_libs= ;;
esac
deb=$debs/cubed_${version}-${release}_${arch}.deb
dev=$debs/cubed-dev_${version}-${release}_${arch}.deb
[ -f "$deb" ] || fail "no $deb (ls: $(ls "$debs" 2>&1))"
[ -f "$dev" ] || fail "no $dev"
rm -rf "$work"
mkdir -p "$work"
work=$(cd "$work" && pwd)

# --- contents
dpkg-deb -c "$deb" | awk '{print $6}' | sed 's|^\./|/|; s|/$||' >"$work/cubed.list"
dpkg-deb -c "$dev" | awk '{print $6}' | sed 's|^\./|/|; s|/$||' >"$work/dev.list"
expect() {  # list path...
  list=$1
  shift
  for p in "$@"; do grep -qx "$p" "$list" || fail "$(basename "$list" .list): $p missing; it has:
$(cat "$list")"; done
}
expect "$work/cubed.list" /usr/bin/cubed /usr/bin/cubestat /usr/bin/cube-balancer /usr/bin/cube-balancer-lqr \
  /usr/bin/cubecal /usr/bin/cubeid /usr/bin/cube-sim /usr/bin/cube-replay /etc/cubed/cubed.toml /etc/cubed/balancer.toml /usr/share/cubed/sim.toml \
  /etc/cubed/cubed.toml.d /etc/cubed/cubed.toml.d/README \
  /usr/bin/cube-bridge /etc/cubed/bridge.toml /usr/lib/systemd/system/cube-bridge.service \
  /usr/lib/sysusers.d/cube-bridge.conf /usr/share/doc/cubed/docs/foxglove-layout.json /usr/share/doc/cubed/docs/calibration.md \
  /usr/lib/systemd/system/cubed.service /usr/lib/systemd/system/cube-balancer.service \
  /usr/lib/sysusers.d/cubed.conf /usr/lib/udev/rules.d/60-cubed.rules \
  /usr/share/doc/cubed/copyright /usr/share/doc/cubed/changelog.Debian.gz /usr/share/doc/cubed/README.md \
  /usr/share/doc/cubed/clients/balancer/README.md /usr/share/doc/cubed/shm/README.md
for tool in cubed cubestat cube-balancer cube-balancer-lqr cube-bridge cubecal cubeid cube-sim cube-replay; do
  expect "$work/cubed.list" "/usr/share/man/man1/$tool.1.gz" "/usr/share/bash-completion/completions/$tool"
done
expect "$work/dev.list" /usr/include/cubed/shm/reader.hpp /usr/include/cubed/shm/seqlock.hpp \
  /usr/include/cubed/shm/layout.hpp "/usr/lib/$triplet/libcubed_shm.a" \
  "/usr/lib/$triplet/cmake/cubed/cubedConfig.cmake" "/usr/lib/$triplet/cmake/cubed/cubedConfigVersion.cmake" \
  "/usr/lib/$triplet/cmake/cubed/cubedTargets.cmake" "/usr/lib/$triplet/pkgconfig/cubed-shm.pc" \
  /usr/share/doc/cubed-dev/copyright /usr/share/doc/cubed-dev/changelog.Debian.gz
for l in cubed dev; do
  ! grep -q '^/usr/local' "$work/$l.list" || fail "$l: files under /usr/local: $(grep ^/usr/local "$work/$l.list")"
  ! grep -Eq '_test$|gtest|gmock|benchmark' "$work/$l.list" || fail "$l: test files: $(grep -E '_test$|gtest|gmock|benchmark' "$work/$l.list")"
done
! grep -q '^/usr/include' "$work/cubed.list" || fail "cubed ships headers (they belong in cubed-dev)"
say "contents: $(grep -c . "$work/cubed.list") paths in cubed, $(grep -c . "$work/dev.list") in cubed-dev: ok"

# --- control fields and conffiles
[ "$(dpkg-deb -f "$deb" Architecture)" = "$arch" ] || fail "cubed: Architecture $(dpkg-deb -f "$deb" Architecture)"
[ "$(dpkg-deb -f "$dev" Architecture)" = "$arch" ] || fail "cubed-dev: Architecture $(dpkg-deb -f "$dev" Architecture)"
depends=$(dpkg-deb -f "$deb" Depends)
for d in libc6 libgpiod libsystemd0 libfmt systemd $suite_libs; do
  echo "$depends" | grep -q "$d" || fail "cubed: Depends has no $d: $depends"
done
dpkg-deb -f "$dev" Depends | grep -q libboost-dev || fail "cubed-dev: Depends has no libboost-dev"
dpkg-deb --ctrl-tarfile "$deb" | tar -x -O ./conffiles >"$work/conffiles" || fail "cubed: no conffiles"
for c in /etc/cubed/cubed.toml /etc/cubed/balancer.toml /etc/cubed/bridge.toml /etc/cubed/cubed.toml.d/README; do
  grep -qx "$c" "$work/conffiles" || fail "cubed: $c is not a conffile: $(cat "$work/conffiles")"
done
dpkg-deb --ctrl-tarfile "$deb" | tar -t | grep -qx './postinst' || fail "cubed: no postinst"
say "Depends: $depends"
say "conffiles: $(tr '\n' ' ' <"$work/conffiles")"

# --- lintian, this release's: errors and warnings fail, infos are shown.
lintian --tag-display-limit 0 "$deb" "$dev" >"$work/lintian.txt" 2>&1 || true
errors=$(grep -c '^E:' "$work/lintian.txt" || true)
warnings=$(grep -c '^W:' "$work/lintian.txt" || true)
say "lintian $(lintian --version | sed 's/^Lintian v//'): $errors errors, $warnings warnings, $(grep -c '^I:' "$work/lintian.txt" || true) infos"
grep -v 'running with root privileges is not recommended' "$work/lintian.txt" | sed 's/^/  /'
[ "$errors" -eq 0 ] && [ "$warnings" -eq 0 ] || fail "lintian reports errors or warnings"

# --- unpacked into a scratch root: the units as systemd reads them there.
root=$work/root
mkdir -p "$root/usr/lib/systemd/system"
dpkg -x "$deb" "$root"
dpkg -x "$dev" "$root"
for u in /lib/systemd/system/*.target /lib/systemd/system/*.slice; do
  [ -e "$root/usr/lib/systemd/system/$(basename "$u")" ] || cp "$u" "$root/usr/lib/systemd/system/"
done
grep -qx 'ExecStart=/usr/bin/cubed --config /etc/cubed/cubed.toml' "$root/usr/lib/systemd/system/cubed.service" ||
  fail "cubed.service: $(grep ^Exec "$root/usr/lib/systemd/system/cubed.service")"
msgs=$(systemd-analyze verify --root="$root" cubed.service cube-balancer.service cube-bridge.service 2>&1) || fail "systemd-analyze verify: $msgs"
[ -z "$msgs" ] || fail "systemd-analyze verify: $msgs"
say "systemd-analyze verify --root (dpkg -x): ok"
file "$root/usr/bin/cubed" | grep -q "$( [ "$arch" = arm64 ] && echo 'ARM aarch64' || echo 'x86-64')" ||
  fail "/usr/bin/cubed is not an $arch binary: $(file "$root/usr/bin/cubed")"
file "$root/usr/bin/cubed" | grep -q 'stripped' && ! file "$root/usr/bin/cubed" | grep -q 'not stripped' ||
  fail "/usr/bin/cubed is not stripped"
$run "$root/usr/bin/cubed" --check-config "$root/etc/cubed/cubed.toml" >/dev/null ||
  fail "the packaged cubed refuses the packaged cubed.toml"
say "the packaged cubed accepts the packaged cubed.toml"

# --- an outside controller against cubed-dev: find_package(cubed) and pkg-config.
consumer=$src/tests/shm/install_consumer
toolchain=
[ "$arch" = arm64 ] && toolchain="-DCMAKE_TOOLCHAIN_FILE=$src/cmake/toolchains/aarch64-linux-gnu.cmake"
# shellcheck disable=SC2086
cmake -S "$consumer" -B "$work/consumer-cmake" -G Ninja $toolchain "-DCMAKE_PREFIX_PATH=$root/usr" \
  >"$work/consumer-cmake.log" 2>&1 || { cat "$work/consumer-cmake.log"; fail "find_package(cubed) against cubed-dev"; }
cmake --build "$work/consumer-cmake" >>"$work/consumer-cmake.log" 2>&1 ||
  { cat "$work/consumer-cmake.log"; fail "building the find_package consumer"; }
$run "$work/consumer-cmake/consumer" || fail "the find_package consumer"
pcdir=$root/usr/lib/$triplet/pkgconfig
flags=$(PKG_CONFIG_LIBDIR="$pcdir" pkg-config --cflags --libs cubed-shm) || fail "pkg-config cubed-shm"
# shellcheck disable=SC2086
$cxx -std=c++20 -o "$work/consumer-pc" "$consumer/consumer.cpp" $flags || fail "building with pkg-config: $flags"
$run "$work/consumer-pc" || fail "the pkg-config consumer"
say "outside controller: find_package(cubed) and pkg-config cubed-shm ($flags): ok"

# --- installed for real (CI only): user created, nothing enabled, conffile kept, purge.
if [ "${CUBED_PACKAGE_INSTALL_TEST:-0}" = 1 ] && [ "$arch" = "$(dpkg --print-architecture)" ]; then
  [ "$(id -u)" -eq 0 ] || fail "CUBED_PACKAGE_INSTALL_TEST=1 needs root"
  ! dpkg-query -W cubed >/dev/null 2>&1 || fail "cubed is already installed on this machine; not touching it"
  apt-get install -y -qq "$deb" >"$work/install.log" 2>&1 || { cat "$work/install.log"; fail "apt-get install $deb"; }
  getent passwd cubed >/dev/null || fail "postinst created no user cubed"
  for g in i2c gpio; do id -nG cubed | tr ' ' '\n' | grep -qx $g || fail "user cubed is not in group $g: $(id cubed)"; done
  enabled=$(find /etc/systemd/system -name 'cube*.service' 2>/dev/null)
  [ -z "$enabled" ] || fail "the package enabled units: $enabled"
  echo "# calibrated on this cube" >>/etc/cubed/cubed.toml
  dpkg -i "$deb" >"$work/reinstall.log" 2>&1 || { cat "$work/reinstall.log"; fail "reinstall"; }
  grep -q "calibrated on this cube" /etc/cubed/cubed.toml || fail "reinstall overwrote the edited /etc/cubed/cubed.toml"
  dpkg --purge cubed >"$work/purge.log" 2>&1 || { cat "$work/purge.log"; fail "dpkg --purge cubed"; }
  [ ! -e /etc/cubed/cubed.toml ] || fail "purge left /etc/cubed/cubed.toml"
  [ ! -e /etc/cubed/cubed.toml.d ] || fail "purge left /etc/cubed/cubed.toml.d: $(ls -A /etc/cubed/cubed.toml.d)"
  [ ! -e /usr/bin/cubed ] || fail "purge left /usr/bin/cubed"
  say "installed: user cubed (groups $(id -nG cubed)), nothing enabled; reinstall kept the edited conffile; purged"
fi
say "all checks passed"
