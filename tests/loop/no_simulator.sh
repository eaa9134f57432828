#!/bin/bash
# The production binaries contain no simulator; the simulated cube is the plug-in's alone.
# usage: no_simulator.sh NM PLUGIN CONTROL BINARY...
#   CONTROL: a binary that does contain the simulator (cube-sim), so a pattern that matched
#   nothing (a renamed namespace, a stripped build) fails here instead of passing silently.
set -u
nm=$1 plugin=$2 control=$3
shift 3
fail=0
sim_symbols() { "$nm" -C --defined-only "$1" | grep -cE 'cubed::sim::|cubed::lsm9ds0::FakeLsm9ds0Bus'; }

n=$(sim_symbols "$control")
echo "$(basename "$control"): $n simulator symbols (the control: expected some)"
[ "$n" -gt 0 ] || { echo "FAIL: no simulator symbol found in the control $control: the check cannot see them"; fail=1; }

for exe in "$@"; do
  n=$(sim_symbols "$exe")
  echo "$(basename "$exe"): $n simulator symbols"
  if [ "$n" -ne 0 ]; then
    echo "FAIL: $exe contains the simulator:"
    "$nm" -C --defined-only "$exe" | grep -E 'cubed::sim::|FakeLsm9ds0Bus' | head -5
    fail=1
  fi
done

n=$(sim_symbols "$plugin")
echo "$(basename "$plugin"): $n simulator symbols"
[ "$n" -gt 0 ] || { echo "FAIL: the plug-in $plugin has no simulator in it"; fail=1; }
# Its libraries stay inside it: of the project's symbols, the one entry point is all it
# exports (libstdc++'s own type information, std::, is exported by every C++ object).
exports=$("$nm" -DC --defined-only "$plugin" | grep -v ' std::' | grep 'cubed' | awk '{print $3}' | sort | tr '\n' ' ')
echo "$(basename "$plugin") exports: $exports"
[ "$exports" = "cubed_simulation_plugin " ] || { echo "FAIL: expected it to export only cubed_simulation_plugin"; fail=1; }
exit $fail
