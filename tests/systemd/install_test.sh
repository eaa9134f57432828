#!/bin/sh
# install_test.sh BUILD_DIR SOURCE_DIR WORK_DIR: `cmake --install` of this build (configured with whatever
# prefix) into scratch roots, as a package or `make install PREFIX=` would:
#   --prefix /usr        units in /usr/lib/systemd/system naming /usr/bin/cubed and
#                        /etc/cubed/cubed.toml; the config in /etc/cubed; sysusers and udev files;
#                        `systemd-analyze verify --root` passes, which checks that every
#                        ExecStart= binary exists in that root; the installed cubed accepts the
#                        installed config, which is the path the binary uses by default;
#   --prefix /usr/local  binaries and units under /usr/local, the config still in /etc/cubed;
#   a second install     keeps the operator's edited /etc/cubed/cubed.toml, shipping cubed.toml.new.
set -eu
build=$1 src=$2 work=$3
command -v systemd-analyze >/dev/null || { echo "systemd-analyze missing (package systemd)"; exit 1; }
fail() { echo "FAIL: $*"; exit 1; }

install_into() {  # root prefix
  rm -rf "$1"
  mkdir -p "$1"
  DESTDIR="$1" cmake --install "$build" --prefix "$2" >"$1.log" 2>&1 || { cat "$1.log"; fail "install into $1"; }
}

# systemd's own units (targets, slices) for the scratch root, as on any system.
with_base_units() {
  mkdir -p "$1/usr/lib/systemd/system"
  for u in /lib/systemd/system/*.target /lib/systemd/system/*.slice; do
    [ -e "$1/usr/lib/systemd/system/$(basename "$u")" ] || cp "$u" "$1/usr/lib/systemd/system/"
  done
}

exec_paths() {  # unit: the program of every Exec*= line
  sed -n 's/^Exec[A-Za-z]*=[-@:+!]*\([^ ]*\).*/\1/p' "$1"
}

# --- prefix /usr: what a package installs.
root=$work/usr
install_into "$root" /usr
for f in usr/bin/cubed usr/bin/cubestat usr/bin/cube-balancer etc/cubed/cubed.toml etc/cubed/balancer.toml \
         usr/bin/cube-bridge etc/cubed/bridge.toml usr/lib/systemd/system/cube-bridge.service \
         usr/lib/sysusers.d/cube-bridge.conf \
         usr/lib/systemd/system/cubed.service usr/lib/systemd/system/cube-balancer.service \
         usr/lib/sysusers.d/cubed.conf usr/lib/udev/rules.d/60-cubed.rules usr/share/doc/cubed/README.md \
         usr/share/doc/cubed/docs/physics.md etc/cubed/cubed.toml.d/README; do
  [ -e "$root/$f" ] || fail "--prefix /usr: /$f not installed"
done
[ ! -e "$root/usr/etc" ] || fail "--prefix /usr: something went to /usr/etc: $(ls -R "$root/usr/etc")"
unit=$root/usr/lib/systemd/system/cubed.service
grep -qx 'ExecStart=/usr/bin/cubed --config /etc/cubed/cubed.toml' "$unit" || fail "cubed.service: $(grep ^Exec "$unit")"
grep -q '/usr/local' "$unit" && fail "cubed.service names /usr/local: $(grep /usr/local "$unit")"
for u in "$unit" "$root/usr/lib/systemd/system/cube-balancer.service" "$root/usr/lib/systemd/system/cube-bridge.service"; do
  for p in $(exec_paths "$u"); do
    [ -x "$root$p" ] || fail "$(basename "$u"): $p is not an executable in the installed tree"
  done
done
bunit=$root/usr/lib/systemd/system/cube-balancer.service
for line in 'Type=notify' 'NotifyAccess=main' 'WatchdogSec=1s' \
            'ExecStopPost=/usr/bin/cube-balancer --safe-off --config /etc/cubed/balancer.toml' \
            'User=cube-balancer' 'Group=cubed' 'RuntimeDirectory=cube-balancer' 'RuntimeDirectoryMode=0700'; do
  grep -qx "$line" "$bunit" || fail "cube-balancer.service: no '$line': $(grep -E '^(Type|Exec|Watchdog|User|Group|Runtime)' "$bunit")"
done
# The security model: cubed alone writes the state segment (its owner), cube-balancer reads it
# from group cubed as a user of its own, and each keeps its writer lock in its own directory.
for line in 'User=cubed' 'Group=cubed' 'RuntimeDirectory=cubed' 'RuntimeDirectoryMode=0700'; do
  grep -qx "$line" "$unit" || fail "cubed.service: no '$line'"
done
sysusers=$root/usr/lib/sysusers.d/cubed.conf
for line in 'u cubed -:cubed "cubed real-time state estimator" -' 'u cube-balancer -:cubed "cube-balancer motor controller" -'; do
  grep -qxF "$line" "$sysusers" || fail "sysusers: no '$line': $(grep '^u' "$sysusers")"
done
# The unit's ExecStopPost= on the shipped (simulator) config: nothing to drive, exit 0.
"$root/usr/bin/cube-balancer" --safe-off --config "$root/etc/cubed/balancer.toml" \
  || fail "the installed cube-balancer --safe-off failed on the installed balancer.toml"
with_base_units "$root"
msgs=$(systemd-analyze verify --root="$root" cubed.service cube-balancer.service cube-bridge.service 2>&1) || fail "verify: $msgs"
[ -z "$msgs" ] || fail "verify: $msgs"
echo "--prefix /usr: systemd-analyze verify --root: ok"
"$root/usr/bin/cubed" --check-config "$root/etc/cubed/cubed.toml" || fail "the installed cubed refuses the installed config"
grep -qx 'ExecStart=/usr/bin/cube-bridge --config /etc/cubed/bridge.toml' "$root/usr/lib/systemd/system/cube-bridge.service" ||
  fail "cube-bridge.service: $(grep ^Exec "$root/usr/lib/systemd/system/cube-bridge.service")"
"$root/usr/bin/cube-bridge" --check-config "$root/etc/cubed/bridge.toml" || fail "the installed cube-bridge refuses the installed bridge.toml"
# Each program names the file it reads by default: --check-config without FILE checks it, and
# its first line starts with that path ("PATH: ok", "PATH: cannot open ..." or "PATH:LINE: ...").
for tool in cubed:cubed.toml cube-balancer:balancer.toml cube-bridge:bridge.toml; do
  default=$("$root/usr/bin/${tool%%:*}" --check-config 2>&1 | sed -n '1s/\(:[0-9]*\)\{0,1\}: .*//p')
  [ "$default" = "/etc/cubed/${tool#*:}" ] || fail "${tool%%:*}'s default config is '$default', not /etc/cubed/${tool#*:}"
done
for unit in cubed:cubed.toml cube-balancer:balancer.toml cube-bridge:bridge.toml; do
  grep -q "^ExecStart=/usr/bin/${unit%%:*} .*--config /etc/cubed/${unit#*:}" "$root/usr/lib/systemd/system/${unit%%:*}.service" ||
    fail "${unit%%:*}.service does not start it on /etc/cubed/${unit#*:}: $(grep ^ExecStart "$root/usr/lib/systemd/system/${unit%%:*}.service")"
done

# --- a second install keeps the operator's configuration.
echo "# calibrated on the cube" >>"$root/etc/cubed/cubed.toml"
DESTDIR="$root" cmake --install "$build" --prefix /usr >"$root.log2" 2>&1 || { cat "$root.log2"; fail "reinstall"; }
grep -q "calibrated on the cube" "$root/etc/cubed/cubed.toml" || fail "reinstall overwrote /etc/cubed/cubed.toml"
cmp -s "$root/etc/cubed/cubed.toml.new" "$src/config/cubed.toml" || fail "reinstall: no shipped cubed.toml.new beside the kept file"
grep -q "Kept: $root/etc/cubed/cubed.toml" "$root.log2" || fail "reinstall did not say it kept the file"
echo "reinstall: the operator's /etc/cubed/cubed.toml kept, cubed.toml.new beside it"

# --- prefix /usr/local: make install's default.
root=$work/usr_local
install_into "$root" /usr/local
unit=$root/usr/local/lib/systemd/system/cubed.service
grep -qx 'ExecStart=/usr/local/bin/cubed --config /etc/cubed/cubed.toml' "$unit" || fail "/usr/local unit: $(grep ^Exec "$unit")"
[ -e "$root/etc/cubed/cubed.toml" ] || fail "--prefix /usr/local: no /etc/cubed/cubed.toml"
[ -x "$root/usr/local/bin/cubed" ] || fail "--prefix /usr/local: no /usr/local/bin/cubed"
echo "--prefix /usr/local: units under /usr/local, config in /etc/cubed: ok"
rm -rf "$work"
