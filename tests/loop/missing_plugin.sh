#!/bin/bash
# cubed without its simulated-hardware plug-in: the simulated cube is refused at start-up with
# a message naming the plug-in and where it was looked for (exit 1, an installation problem,
# not a configuration error), while the cube's own configuration needs no plug-in at all.
# usage: missing_plugin.sh CUBED SIM_TOML CUBE_TOML
set -u
cubed=$1 sim_toml=$2 cube_toml=$3
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cp "$cubed" "$dir/cubed"  # alone: no cubed-sim-hardware.so beside it, none installed relative to it
fail=0

"$dir/cubed" --check-config "$sim_toml" >"$dir/out" 2>"$dir/err"
rc=$?
echo "bus.kind = fake without the plug-in: exit $rc"; cat "$dir/err"
[ "$rc" -eq 1 ] || { echo "FAIL: expected exit 1"; fail=1; }
grep -q 'needs the simulated-hardware plug-in cubed-sim-hardware.so' "$dir/err" || { echo "FAIL: the plug-in is not named"; fail=1; }
grep -q "$dir/cubed-sim-hardware.so: not there" "$dir/err" || { echo "FAIL: where it looked is not said"; fail=1; }

"$dir/cubed" --config "$sim_toml" --shm "/cubed.test.$$.noplugin" --allow-non-rt --cycles 1 >"$dir/out" 2>"$dir/err"
rc=$?
echo "starting on the simulated cube without the plug-in: exit $rc"
[ "$rc" -eq 1 ] || { echo "FAIL: expected exit 1"; cat "$dir/err"; fail=1; }
[ ! -e "/dev/shm/cubed.test.$$.noplugin" ] || { echo "FAIL: a segment was created before the check"; fail=1; }

"$dir/cubed" --check-config "$cube_toml" >"$dir/out" 2>"$dir/err"
rc=$?
echo "the cube's own config (bus.kind = linux) without the plug-in: exit $rc"
[ "$rc" -eq 0 ] || { echo "FAIL: the real cube must not need the plug-in"; cat "$dir/err"; fail=1; }
exit $fail
