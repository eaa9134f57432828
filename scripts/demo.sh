#!/bin/sh
# make demo: run cubed on the simulated cube (config/sim.toml: fake LSM9DS0 bus, timerfd
# data-ready, simulated plant lying on its face), start cube-balancer (config/balancer.toml),
# which jumps the cube up and balances it, and show it live with cubestat until Ctrl-C, or for
# DURATION s. cube-bridge serves it to Foxglove beside (the URL is printed; BRIDGE_LISTEN=
# ADDRESS:PORT, default 127.0.0.1:8765; the demo goes on without it if the port is taken).
# usage: scripts/demo.sh BUILD_DIR DURATION   (DURATION 0 = until Ctrl-C)
set -eu
build=$1
duration=${2:-0}
top=$(cd "$(dirname "$0")/.." && pwd)
cubed="$build/service/loop/cubed"
cubestat="$build/clients/cubestat/cubestat"
balancer="$build/clients/balancer/cube-balancer"
bridge="$build/clients/bridge/cube-bridge"
config="$top/config/sim.toml"
# A segment of its own, so the demo never collides with a cubed that runs on this machine.
shm="/cubed.demo.$$"

# Real-time priority needs root or CAP_SYS_NICE; without them the demo still runs, degraded.
# The balancer runs at SCHED_FIFO 70, below cubed's loop (80), as systemd/cube-balancer.service
# starts it.
rt_flag=""
balancer_rt=""
if [ "$(id -u)" -ne 0 ]; then
  rt_flag="--allow-non-rt"
  echo "demo: not root, running without real-time priority (--allow-non-rt)" >&2
elif command -v chrt >/dev/null; then
  balancer_rt="chrt -f 70"
fi

"$cubed" --config "$config" --shm "$shm" $rt_flag 2>"$build/demo-cubed.log" &
cubed_pid=$!
balancer_pid=""
bridge_pid=""
cleanup() {
  [ -n "$bridge_pid" ] && kill -TERM "$bridge_pid" 2>/dev/null || true
  # The controller first: it turns the motor off as it stops.
  [ -n "$balancer_pid" ] && kill -TERM "$balancer_pid" 2>/dev/null || true
  [ -n "$balancer_pid" ] && wait "$balancer_pid" 2>/dev/null || true
  kill -TERM "$cubed_pid" 2>/dev/null || true
  wait "$cubed_pid" 2>/dev/null || true
}
trap cleanup EXIT
trap 'exit 0' INT TERM

# Wait for the first published sample (at most 5 s) before showing anything.
i=0
until "$cubestat" --shm "$shm" --once >/dev/null 2>&1; do
  i=$((i + 1))
  if [ $i -gt 50 ] || ! kill -0 "$cubed_pid" 2>/dev/null; then
    echo "demo: cubed did not come up; its log ($build/demo-cubed.log):" >&2
    cat "$build/demo-cubed.log" >&2
    exit 1
  fi
  sleep 0.1
done

# The controller: it waits for cubed's first valid sample, spins the wheel up, brakes, and
# catches the cube upright (about 1.5 s from the start).
$balancer_rt "$balancer" --config "$top/config/balancer.toml" --shm "$shm" --auto-start \
  2>"$build/demo-balancer.log" &
balancer_pid=$!
echo "demo: cubed (pid $cubed_pid) on the simulated cube, cube-balancer (pid $balancer_pid) jumping it up;" \
     "logs in $build/demo-*.log" >&2

# Foxglove: cube-bridge on the same segment, read-only, at SCHED_OTHER.
if [ -x "$bridge" ]; then
  "$bridge" --config "$top/config/bridge.toml" --shm "$shm" --listen "${BRIDGE_LISTEN:-127.0.0.1:8765}" \
    2>"$build/demo-bridge.log" &
  bridge_pid=$!
  i=0
  until grep -q "serving ws://" "$build/demo-bridge.log" 2>/dev/null; do
    i=$((i + 1))
    if [ $i -gt 30 ] || ! kill -0 "$bridge_pid" 2>/dev/null; then
      echo "demo: cube-bridge did not start (going on without it):" >&2
      cat "$build/demo-bridge.log" >&2
      bridge_pid=""
      break
    fi
    sleep 0.1
  done
  if [ -n "$bridge_pid" ]; then
    url=$(sed -n 's/.*serving \(ws:[^ ]*\).*/\1/p' "$build/demo-bridge.log" | head -n 1)
    echo "demo: Foxglove: Open connection -> Foxglove WebSocket -> $url" \
         "(layout: $top/docs/foxglove-layout.json)" >&2
  fi
fi

if [ "$duration" -gt 0 ]; then
  # A fixed run: one line per second, then a final health check of the state.
  "$cubestat" --shm "$shm" 1 "$duration"
  "$cubestat" --shm "$shm" --once
elif [ -t 1 ]; then
  "$cubestat" --shm "$shm" --watch
else
  "$cubestat" --shm "$shm" 1
fi
