#!/usr/bin/env bash
# make accuracy: runs every simulator scenario (and taps and rock again with the dies at their
# worst sample phases, NAME@late) through cube-sim (config/sim.toml's plant and
# datasheet-level sensor noise, its default seed), then `accuracy` replays each raw log in the
# three estimator modes (baseline, fused, model; the model mode's inputs are the drive columns cube-sim
# writes into the raw log) through the service's own path and prints the error table. The
# calibration is fitted from the static poses and, for z (theta), the two face poses.
# Usage: scripts/accuracy.sh BUILD_DIR [OUT_DIR]   (OUT_DIR default BUILD_DIR/accuracy)
set -euo pipefail

if [[ $# -lt 1 ]]; then
  echo "usage: $0 BUILD_DIR [OUT_DIR]" >&2
  exit 2
fi
build=$1
root=$(cd "$(dirname "$0")/.." && pwd)
out=${2:-$build/accuracy}
config=$root/config/sim.toml
sim=$build/sim/cube-sim
tool=$build/bench/accuracy/accuracy
for exe in "$sim" "$tool"; do
  if [[ ! -x $exe ]]; then
    echo "$0: $exe not built (cmake --build $build --target cube-sim accuracy)" >&2
    exit 2
  fi
done
mkdir -p "$out"

# The calibration poses (docs/physics.md §7), then the moving scenarios.
poses=(static:-45 static:-30 static:-15 static:0 static:15 static:30 static:45)
# The cube lying on its two large faces: they calibrate the accelerometer z axes, so theta.
faces=(face:z-up face:z-down)
moving=(balance taps rock fall jumpup)
declare -A duration_s=([balance]=30 [taps]=30 [rock]=30 [fall]=3 [jumpup]=8)

for s in "${poses[@]}" "${faces[@]}" "${moving[@]}"; do
  name=${s//:/_}
  "$sim" --config "$config" --scenario "$s" --duration "${duration_s[$s]:-5}" \
    --out "$out/$name.raw.csv" --truth "$out/$name.truth.csv"
done

# The worst case of the dies' sample phases: every free-running die fixed (no clock error) just
# after a conversion at the edge, so its newest reading is almost one of its periods old
# ([sim.sensors] clock_phase). Logged as NAME@late.
late_config=$out/sim-late.toml
sed -e 's/^clock_error_max = .*/clock_error_max = 0.0/' -e '/^clock_error_max = /a clock_phase = 0.02' \
  "$config" > "$late_config"
grep -q '^clock_phase = 0.02' "$late_config" || { echo "$0: could not derive $late_config" >&2; exit 2; }
late=()
for s in taps rock; do
  "$sim" --config "$late_config" --scenario "$s" --duration "${duration_s[$s]}" \
    --out "$out/$s@late.raw.csv" --truth "$out/$s@late.truth.csv"
  late+=("$s@late")
done

pose_args=()
for p in "${poses[@]}"; do pose_args+=(--pose "$p"); done
for f in "${faces[@]}"; do pose_args+=(--face "$f"); done
"$tool" --config "$config" --dir "$out" --scenario "${poses[@]}" "${moving[@]}" "${late[@]}" "${pose_args[@]}"
