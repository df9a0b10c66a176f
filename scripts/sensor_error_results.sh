#!/usr/bin/env bash
# What each simulated sensor error costs threedro's DRO (dro-gd), with and without the matching
# estimator correction: SE(2) KITTI drift and planar velocity RMSE, as the Markdown table of
# docs/results.md ("Sensor errors"). Self-contained: simulates, runs, evaluates.
#
#   scripts/sensor_error_results.sh [BUILD_DIR] [DURATION_S] [SCENE] [ROUTE]
#
# Defaults: build, 60 s, suburbs, loop (from rest, so the gyro bias can be initialised). One
# simulated sequence per error (docs/simulator.md, "Sensor errors"). Environment: WORK (keep the
# sequences and runs there; existing sequences are reused), CASES (a subset of the case names).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$root/build}"
duration="${2:-60}"
scene="${3:-suburbs}"
route="${4:-loop}"
bin="$build/bin/threedro"
[[ -x "$bin" ]] || { echo "no $bin (build the threedro target first)" >&2; exit 1; }
if [[ -n "${WORK:-}" ]]; then
  work="$WORK"
  mkdir -p "$work"
else
  work="$(mktemp -d)"
  trap 'rm -rf "$work"' EXIT
fi
name=boreas-2025-01-01-00-00

# Simulated sequences: name and the simulate flags of its error.
declare -A sims=(
  [exact]=""
  [vy_bias]="--doppler_vy_bias_mps 0.11"
  [range_scale]="--range_scale_error 3e-4"
  [time_offset]="--radar_time_offset_ms 1"
  [mount_yaw]="--mount_yaw_error_deg 0.1"
  [gyro_bias]="--gyro_bias_dps 2.7778e-4"
  [gyro_bias_x36]="--gyro_bias_dps 0.01"
  [dataset]="--sensor_errors dataset"
)
simulate() {
  local s="$1" seq="$work/sim/$1/$name"
  if [[ ! -f "$seq/applanix/radar_poses.csv" ]]; then
    # shellcheck disable=SC2086
    "$bin" simulate --out "$seq" --route "$route" --scene "$scene" --duration_s "$duration" \
      --progress=false ${sims[$s]} >&2
  fi
}

# Estimator configurations: the radar's file with the correction off (vy_bias_prior 0, the
# nominal Doppler constant, no gyro-bias estimation) or on, one correction at a time.
base="$work/base.yaml"
sed 's/vy_bias_prior: 0.11/vy_bias_prior: 0.0/' "$root/data/config/boreas_rt.yaml" > "$base"
printf 'radar:\n  beta_corr_fact: 1.0\n' > "$work/beta_off.yaml"
printf 'estimation:\n  vy_bias_prior: 0.11\n' > "$work/vy_on.yaml"
printf 'estimation:\n  gyro_bias_estimation: false\n' > "$work/gyro_off.yaml"
# The range-scale correction: the bin size (and offset) the error implies.
printf 'radar:\n  range_resolution: %s\n  range_offset: %s\n' \
  "$(awk 'BEGIN { printf "%.9f", 0.04381 / 1.0003 }')" \
  "$(awk 'BEGIN { printf "%.9f", -0.31 / 1.0003 }')" > "$work/range_on.yaml"

# case | simulated sequence | extra config files | error | correction
cases=(
  "exact|exact||none|-"
  "doppler_off|exact|beta_off.yaml|Doppler constant 0.944 x nominal (always simulated)|off: beta_corr_fact 1.0"
  "doppler_on|exact||Doppler constant 0.944 x nominal (always simulated)|on: beta_corr_fact 0.944"
  "vy_off|vy_bias||lateral Doppler bias 0.11 m/s|off: vy_bias_prior 0"
  "vy_on|vy_bias|vy_on.yaml|lateral Doppler bias 0.11 m/s|on: vy_bias_prior 0.11"
  "range_off|range_scale||range scale +3e-4|off: range_resolution 0.04381"
  "range_on|range_scale|range_on.yaml|range scale +3e-4|on: range_resolution and range_offset / 1.0003"
  "time|time_offset||radar clock +1 ms|(no key)"
  "yaw|mount_yaw||mount yaw 0.1 deg|(no key)"
  "gyro_off|gyro_bias|gyro_off.yaml|gyro bias 1 deg/h per axis|off: gyro_bias_estimation false"
  "gyro_on|gyro_bias||gyro bias 1 deg/h per axis|on: gyro_bias_estimation true"
  "gyro36_off|gyro_bias_x36|gyro_off.yaml|gyro bias 36 deg/h per axis|off: gyro_bias_estimation false"
  "gyro36_on|gyro_bias_x36||gyro bias 36 deg/h per axis|on: gyro_bias_estimation true"
  "dataset_off|dataset|beta_off.yaml gyro_off.yaml|all of the dataset preset|all off"
  "dataset_on|dataset|vy_on.yaml range_on.yaml|all of the dataset preset|all on"
)
rev="$(git -C "$root" describe --always --dirty 2>/dev/null || echo unknown)"
echo "Simulated \`$scene\` on route \`$route\`, ${duration} s from rest; threedro $rev, dro-gd;" \
  "\`scripts/sensor_error_results.sh\`."
echo
echo "| error (simulated) | correction | KITTI SE(2) t [%] | r [deg/100 m] | velocity RMSE x / y [m/s] | velocity mean error x / y [m/s] |"
echo "|---|---|---|---|---|---|"
for c in "${cases[@]}"; do
  IFS='|' read -r id s extra err corr <<< "$c"
  if [[ -n "${CASES:-}" && " $CASES " != *" $id "* ]]; then continue; fi
  simulate "$s"
  out="$work/run/$id"
  rm -rf "$out"
  cfg=(--config "$base")
  for f in $extra; do cfg+=(--config "$work/$f"); done
  "$bin" run --sequence "$work/sim/$s/$name" --out "$out" --mode dro-gd "${cfg[@]}" \
    --progress=false --threads 1 >&2
  eval_txt="$("$bin" evaluate --pred "$out/odometry_se2" --gt "$work/sim/$s" --mode se2 \
    --velocity "$out/velocities")"
  echo "$eval_txt" >&2
  kitti="$(echo "$eval_txt" | awk '$1 == "average" { printf "%s | %s", $2, $4; exit }')"
  vel="$(echo "$eval_txt" | awk '$1 == "all" { printf "%.3f / %.3f | %+.3f / %+.3f", $2, $3, $5, $6; exit }')"
  echo "| $err | ${corr:--} | ${kitti:-n/a} | ${vel:-n/a} |"
done
