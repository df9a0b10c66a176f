#!/usr/bin/env bash
# DRO on a simulated Boreas-RT sequence driven by the shared real trajectory
# (boreas-2021-09-02-11-42): planar body-velocity RMSE and SE(2) KITTI error for modes dro-g and
# dro-gd, as the Markdown table of docs/results.md. Self-contained: simulates, runs, evaluates.
#
#   scripts/dro_results.sh [BUILD_DIR] [DURATION_S] [SCENE] [START_S]
#
# Defaults: build, 120 s, suburbs, from t = 100 s into the trajectory. Environment: MODES (default
# "dro-g dro-gd"), WORK (keep the simulated sequence and the runs there instead of a temp folder;
# an existing simulated sequence in WORK is reused), EXTRA_RUN_FLAGS (added to every `run`).
# Writes the table to stdout (progress and the tools' own output go to stderr).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$root/build}"
duration="${2:-120}"
scene="${3:-suburbs}"
start="${4:-100}"
modes="${MODES:-dro-g dro-gd}"
bin="$build/bin/threedro"
traj="$root/../shared/data/boreas-2021-09-02-11-42/applanix/radar_poses.csv"
[[ -x "$bin" ]] || { echo "no $bin (build the threedro target first)" >&2; exit 1; }
[[ -f "$traj" ]] || { echo "no shared trajectory at $traj" >&2; exit 1; }
if [[ -n "${WORK:-}" ]]; then
  work="$WORK"
  mkdir -p "$work"
else
  work="$(mktemp -d)"
  trap 'rm -rf "$work"' EXIT
fi
name=boreas-2025-01-01-00-00
seq="$work/gt/$name"
if [[ ! -f "$seq/applanix/radar_poses.csv" ]]; then
  "$bin" simulate --out "$seq" --trajectory "$traj" --scene "$scene" --start_s "$start" \
    --duration_s "$duration" --progress=false >&2
fi
# The simulated radar has no lateral Doppler bias: the real RAS6's vy_bias_prior (0.11 m/s) would
# bias dro-gd's heading on it (0.59 % vs 0.12 % on 20 s), so it is zeroed here.
sed 's/vy_bias_prior: 0.11/vy_bias_prior: 0.0/' "$root/data/config/boreas_rt.yaml" > "$work/sim.yaml"
rev="$(git -C "$root" describe --always --dirty 2>/dev/null || echo unknown)"
echo "Simulated \`$scene\`, ${duration} s of boreas-2021-09-02-11-42 from t = ${start} s" \
  "($(ls "$seq/radar" | wc -l) scans); threedro $rev; \`scripts/dro_results.sh\`."
echo
echo "| mode | KITTI SE(2) t [%] | r [deg/100 m] | velocity RMSE x (along) / y [m/s] | velocity mean error x / y [m/s] | degraded scans | scans/s |"
echo "|---|---|---|---|---|---|---|"
for mode in $modes; do
  out="$work/$mode"
  rm -rf "$out"
  # shellcheck disable=SC2086
  "$bin" run --sequence "$seq" --out "$out" --mode "$mode" --config "$work/sim.yaml" \
    --progress=false ${EXTRA_RUN_FLAGS:-} >&2
  log="$out/logs/${name}_dro.log"
  eval_txt="$("$bin" evaluate --pred "$out/odometry_se2" --gt "$work/gt" --mode se2 \
    --velocity "$out/velocities")"
  echo "$eval_txt" >&2
  # KITTI: the 'average' row is "average  t / r  t[%]  r[deg/100m] ..." (paper form first).
  kitti="$(echo "$eval_txt" | awk '$1 == "average" { printf "%s | %s", $2, $4; exit }')"
  vel="$(echo "$eval_txt" | awk '$1 == "all" { printf "%.3f / %.3f | %+.3f / %+.3f", $2, $3, $5, $6; exit }')"
  degraded="$(grep -o 'degraded [0-9]*' "$log" | tail -n 1 | awk '{ print $2 }')"
  rate="$(grep -o "[0-9.]* scans/s" "$log" | tail -n 1 | awk "{ printf \"%.1f\", \$1 }")"
  echo "| $mode | ${kitti:-n/a} | ${vel:-n/a} | ${degraded:-?} | ${rate:-?} |"
done
