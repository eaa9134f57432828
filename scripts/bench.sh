#!/bin/sh
# make bench: the shared-memory benchmark, then the loop's latency against cyclictest.
# usage: scripts/bench.sh BUILD_DIR     (DURATION=S seconds per measurement, default 30)
#
# Latency runs (bench/latency/latency_bench.cpp), each cyclictest first and then cubed on a
# copy of config/sim.toml with [service] cpu = 1 and cpu_dma_latency = true (cyclictest holds
# /dev/cpu_dma_latency at 0 too), both SCHED_FIFO 80 on CPU 1 at 5000 us, one after the other:
#   idle    nothing else running
#   stress  stress-ng --cpu 1 --io 1 --vm 1 --vm-bytes 256M pinned to CPU 0 through both
#   readers 4 readers on the segment (cubestat --watch if built, else spinning readers), no
#           cyclictest: compare its wake-up row with the idle run's
#   side1..N  cubed and cyclictest at the same time, one on each CPU, swapped every run (RUNS,
#           default 5): each run's exact wake-up ratio, their median and spread
#   timerfd1..N, nanosleep1..N, tick1..N  in the same runs, each wait alone in cubed's place
#   quiet / bridge  no cyclictest; cubed alone, then with cube-bridge serving two Foxglove
#           clients (scripts/bridge-load.sh; needs node and the npm packages that the bridge's
#           tests install into BUILD_DIR/node_modules): the wake-up p99 of both is printed
# Figures: printed, and in BUILD_DIR/bench/latency.json (one object per run). ~2 x DURATION
# per run with cyclictest, 4 x DURATION per side-by-side run: about 14 minutes at the default.
set -eu
build=${1:?usage: scripts/bench.sh BUILD_DIR}
duration=${DURATION:-30}
[ "$duration" -gt 0 ] 2>/dev/null || duration=30   # the Makefile's DURATION=0 means "default" here
top=$(cd "$(dirname "$0")/.." && pwd)
out="$build/bench"
mkdir -p "$out"

cubed=$(find "$build/service" -name cubed -type f -perm -u+x 2>/dev/null | head -n 1)
latency_bench="$build/bench/latency/latency_bench"
shm_bench="$build/bench/shm_bench/shm_bench"
cubestat="$build/clients/cubestat/cubestat"
for f in "$cubed" "$latency_bench" "$shm_bench"; do
  [ -n "$f" ] && [ -x "$f" ] || { echo "bench: missing executable ${f:-cubed} in $build (build first)" >&2; exit 1; }
done

echo "== shm_bench =="
"$shm_bench" --benchmark_min_time=0.2

if [ "$(nproc)" -lt 2 ]; then
  echo "bench: needs 2 CPUs (CPU 1 for the loop, CPU 0 for the load); this machine has $(nproc)" >&2
  exit 1
fi
if [ "$(id -u)" -ne 0 ]; then
  echo "bench: not root: cyclictest and cubed cannot take SCHED_FIFO; figures are degraded" >&2
fi
command -v cyclictest >/dev/null || { echo "bench: cyclictest missing (scripts/install-deps.sh: rt-tests)" >&2; exit 1; }

config="$out/latency_sim.toml"
sed -e 's/^cpu = -1$/cpu = 1/' -e 's/^cpu_dma_latency = false$/cpu_dma_latency = true/' \
    -e 's/^allow_non_rt = .*/allow_non_rt = true/' "$top/config/sim.toml" >"$config"
grep -q '^cpu = 1$' "$config" && grep -q '^cpu_dma_latency = true$' "$config" || {
  echo "bench: $top/config/sim.toml no longer has 'cpu = -1' / 'cpu_dma_latency = false' lines to rewrite" >&2
  exit 1
}
json="$out/latency.json"
rm -f "$json"
logs="$out/logs"
mkdir -p "$logs"
run() { "$latency_bench" --cubed "$cubed" --config "$config" --duration "$duration" --cpu 1 --priority 80 \
          --json "$json" --log-dir "$logs" "$@"; }

echo
echo "== latency: idle (cyclictest ${duration} s, then cubed ${duration} s, CPU 1, FIFO 80, 5000 us) =="
run --label idle

echo
echo "== latency: stress-ng on CPU 0 =="
stress-ng --cpu 1 --io 1 --vm 1 --vm-bytes 256M --taskset 0 --timeout "$((2 * duration + 30))s" \
  >"$logs/stress-ng.log" 2>&1 &
stress_pid=$!
trap 'kill "$stress_pid" 2>/dev/null || true' EXIT
sleep 2
run --label stress
kill "$stress_pid" 2>/dev/null || true
wait "$stress_pid" 2>/dev/null || true
trap - EXIT

echo
if [ -x "$cubestat" ]; then
  echo "== latency: 4 x cubestat --watch on the segment (no cyclictest; compare with idle) =="
  run --label readers --cyclictest "" --readers 4 --reader-cmd "$cubestat --watch --shm {shm}"
else
  echo "== latency: 4 spinning readers on the segment (cubestat not built; no cyclictest; compare with idle) =="
  run --label readers --cyclictest "" --readers 4
fi

echo
bridge="$build/clients/bridge/cube-bridge"
if [ -x "$bridge" ] && command -v node >/dev/null && [ -d "$build/node_modules/@foxglove/ws-protocol" ]; then
  echo "== latency: cubed alone, then with cube-bridge serving two Foxglove clients (no cyclictest) =="
  run --label quiet --cyclictest ""
  # The bridge and its clients on CPU 0, away from the loop's CPU 1, as the stress load is.
  export CPU=0
  run --label bridge --cyclictest "" --readers 1 --reader-cmd "$top/scripts/bridge-load.sh $build {shm}"
  unset CPU
  # The two wake-up p99s from latency.json (the segment's bins are at most 6.25 % wide).
  node -e 'const j = require(process.argv[1]); const q = j.quiet.cubed.wakeup.p99_ns, b = j.bridge.cubed.wakeup.p99_ns;
    console.log(`wake-up p99: alone ${q / 1000} us, with cube-bridge and two clients ${b / 1000} us (x${(b / q).toFixed(3)})`);' "$json"
else
  echo "== latency with cube-bridge: skipped (needs $bridge, node, and $build/node_modules from its tests) =="
fi

echo
# Side by side: cubed and cyclictest in the same seconds, one per CPU, the CPUs swapped from run
# to run (RUNS, default 5), so each ratio compares the same machine time and neither CPU is
# favoured; then each run's ratio, their median and their spread.
runs=${RUNS:-5}
[ "$runs" -gt 0 ] 2>/dev/null || runs=5
config0="$out/latency_sim_cpu0.toml"
sed -e 's/^cpu = 1$/cpu = 0/' "$config" >"$config0"
echo "== latency: side by side, $runs x ${duration} s (cubed and cyclictest at once, FIFO 80, CPUs swapped each run) =="
# Each run also times the wait mechanisms alone in cubed's place (latency_bench --wake-path), on
# the simulated data-ready's grid (500 us past whole periods, hw/timerfd_data_ready.hpp):
#   timerfd    ppoll + read on a timerfd, as cubed waits for the simulated edge
#   nanosleep  clock_nanosleep, as cyclictest waits: the benchmark's own floor (a thread that is
#              not cyclictest doing what cyclictest does)
#   tick       nanosleep on whole periods, where every 4th wake-up (HZ = 250) shares the tick's
#              interrupt: why the simulated grid is off whole periods
i=1
while [ "$i" -le "$runs" ]; do
  if [ $((i % 2)) -eq 1 ]; then mine=1 other=0 cfg=$config; else mine=0 other=1 cfg=$config0; fi
  "$latency_bench" --cubed "$cubed" --config "$cfg" --duration "$duration" --cpu "$mine" --priority 80 \
    --side-by-side "$other" --json "$json" --log-dir "$logs" --label "side$i"
  for probe in timerfd:500 nanosleep:500 tick:0; do
    path=${probe%%:*}
    [ "$path" = tick ] && path=nanosleep
    "$latency_bench" --wake-path "$path" --phase-us "${probe#*:}" --duration "$duration" --cpu "$mine" \
      --priority 80 --side-by-side "$other" --json "$json" --log-dir "$logs" --label "${probe%%:*}$i"
  done
  i=$((i + 1))
done
echo
echo "== wake-up against cyclictest in the same seconds: cubed, then each wait alone =="
for prefix in side timerfd nanosleep tick; do
  "$latency_bench" --summarize "$json" --prefix "$prefix"
done

echo
echo "bench: figures in $json, logs in $logs"
