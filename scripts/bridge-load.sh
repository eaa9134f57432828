#!/bin/sh
# bridge-load.sh BUILD_DIR SHM: cube-bridge on segment SHM serving two Foxglove clients
# (tests/bridge/foxglove_client.js with @foxglove/ws-protocol from BUILD_DIR/node_modules),
# until SIGTERM. make bench runs it as a "reader" of the latency run `bridge`. CPU=N pins the
# bridge and its clients (bench.sh: CPU 0, away from the loop's CPU 1, as its stress load is).
set -eu
build=$1 shm=$2
pin=""
[ -n "${CPU:-}" ] && pin="taskset -c $CPU"
top=$(cd "$(dirname "$0")/.." && pwd)
log=$(mktemp)
$pin "$build/clients/bridge/cube-bridge" --config "$top/config/bridge.toml" --shm "$shm" --listen 127.0.0.1:0 2>"$log" &
bridge=$!
node_pid=""
trap 'kill -TERM $node_pid $bridge 2>/dev/null; wait 2>/dev/null; rm -f "$log"' EXIT
trap 'exit 0' TERM INT
i=0
until grep -q "serving ws://" "$log"; do
  i=$((i + 1))
  [ $i -le 50 ] && kill -0 "$bridge" 2>/dev/null || { cat "$log" >&2; exit 1; }
  sleep 0.1
done
url=$(sed -n 's/.*serving \(ws:[^ ]*\).*/\1/p' "$log" | head -n 1)
echo "bridge-load: cube-bridge at $url, two Foxglove clients" >&2
NODE_PATH="$build/node_modules" $pin node "$top/tests/bridge/foxglove_client.js" "$url" 86400 2 -1 /dev/null &
node_pid=$!
wait "$node_pid"
