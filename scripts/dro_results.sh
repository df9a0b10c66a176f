#!/usr/bin/env bash
# DRO on simulated Boreas-RT sequences driven by the shared real trajectory: planar velocity and
# SE(2) KITTI errors for modes dro-g and dro-gd. Usage:
#   scripts/dro_results.sh [BUILD_DIR] [DURATION_S] [SCENE]
# Defaults: build, 120 s, suburbs. Prints the evaluator's tables; paste them into docs/results.md.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$root/build}"
duration="${2:-120}"
scene="${3:-suburbs}"
bin="$build/bin/threedro"
traj="$root/../shared/data/boreas-2021-09-02-11-42/applanix/radar_poses.csv"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
seq="$work/gt/boreas-2025-01-01-00-00"
mkdir -p "$work/gt"
"$bin" simulate --out "$seq" --trajectory "$traj" --scene "$scene" --start_s 100 \
  --duration_s "$duration" --progress=false
# The simulated radar has no lateral Doppler bias: the real RAS6's vy_bias_prior (0.11 m/s) would
# bias dro-gd's heading on it (0.59 % vs 0.12 % on 20 s), so it is zeroed here.
sed 's/vy_bias_prior: 0.11/vy_bias_prior: 0.0/' "$root/data/config/boreas_rt.yaml" > "$work/sim.yaml"
for mode in dro-g dro-gd; do
  "$bin" run --sequence "$seq" --out "$work/$mode" --mode "$mode" \
    --config "$work/sim.yaml" --progress=false
  tail -n 3 "$work/$mode/logs/boreas-2025-01-01-00-00_dro.log"
  echo "== $mode ($scene, $duration s)"
  "$bin" evaluate --pred "$work/$mode/odometry_se2" --gt "$work/gt" --mode se2 \
    --velocity "$work/$mode/velocities" || true
done
