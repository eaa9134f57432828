#!/bin/sh
# make demo-trials: how often does `make demo DURATION=S` balance the cube for the whole run?
# RUNS runs idle, then RUNS runs with `stress-ng --cpu 2` beside it; a run counts as balanced
# when cube-balancer reached balance and never faulted (its exit summary says "faults 0").
# A benchmark, not a test: it prints the counts and each failed run's reason.
# usage: scripts/demo-trials.sh BUILD_DIR [RUNS] [DURATION]
set -eu
build=$1
runs=${2:-10}
duration=${3:-30}
top=$(cd "$(dirname "$0")/.." && pwd)
log="$build/demo-balancer.log"

trial() {  # $1 = label, $2 = run number; prints one line, returns 0 when balanced
  "$top/scripts/demo.sh" "$build" "$duration" >"$build/demo-trial.out" 2>&1 || true
  summary=$(grep "stopped after" "$log" || echo "no exit summary")
  if grep -q "mode 2 -> 3" "$log" && echo "$summary" | grep -q "faults 0"; then
    echo "$1 run $2: balanced; $(echo "$summary" | sed 's/.*); //')"
    return 0
  fi
  # Keep the failed run's logs (the next run overwrites them) and say what the balancer saw.
  keep="$build/demo-trial-$1-$2"
  cp "$log" "$keep-balancer.log"
  cp "$build/demo-cubed.log" "$keep-cubed.log"
  cp "$build/demo-trial.out" "$keep-cubestat.log"
  echo "$1 run $2: FELL OR NEVER BALANCED: $(grep -m1 "mode . -> 4" "$log" || echo "$summary")"
  grep -E "late|cubed \(pid|fault on" "$log" | tail -3 | sed 's/^/    /'
  echo "    logs: $keep-*.log"
  return 1
}

series() {  # $1 = label
  ok=0
  i=1
  while [ "$i" -le "$runs" ]; do
    if trial "$1" "$i"; then ok=$((ok + 1)); fi
    i=$((i + 1))
  done
  echo "$1: balanced for the whole ${duration} s in $ok of $runs runs"
  eval "result_$1=$ok"
}

series idle
if command -v stress-ng >/dev/null; then
  stress-ng --cpu 2 --timeout $((runs * (duration + 10) + 60))s >/dev/null 2>&1 &
  stress=$!
  trap 'kill $stress 2>/dev/null || true' EXIT
  series stress
  kill "$stress" 2>/dev/null || true
else
  echo "stress-ng not installed: no loaded series (apt-get install stress-ng)"
fi
echo "summary: idle $result_idle/$runs${result_stress:+, stress-ng --cpu 2 $result_stress/$runs} (make demo DURATION=$duration)"
