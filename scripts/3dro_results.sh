#!/usr/bin/env bash
# 3DRO results on simulated Boreas-RT sequences, with the paper's protocol (kappa calibrated on
# one sequence, applied to another). Two experiments, run side by side on the 2 cores:
#   A. built-in routes, radar tilted 0.34 deg: calibrate on `hills`, test on `tour` (380 s);
#   B. the shared real trajectory (suburbs scene): calibrate on 300 s starting at 60 s, test on
#      300 s starting at 420 s; once with the trajectory's own radar frame and once with an added
#      0.34 deg tilt.
# Usage: scripts/3dro_results.sh [BUILD_DIR] [OUT_DIR]   (defaults: build, build/results)
# Prints each test run's report.md; docs/results.md quotes them.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$root/build}"
out="${2:-$build/results}"
bin="$build/bin/threedro"
traj="$root/../shared/data/boreas-2021-09-02-11-42/applanix/radar_poses.csv"
mkdir -p "$out"

# calibrate_and_test NAME CALIB_SIM_ARGS TEST_SIM_ARGS
calibrate_and_test() {
  local name="$1" calib_args="$2" test_args="$3"
  local d="$out/$name"
  mkdir -p "$d"
  # shellcheck disable=SC2086
  "$bin" simulate --out "$d/seq/boreas-sim-calib" $calib_args --overwrite --progress=false
  # shellcheck disable=SC2086
  "$bin" simulate --out "$d/seq/boreas-sim-test" $test_args --overwrite --progress=false
  "$bin" run --sequence "$d/seq/boreas-sim-calib" --out "$d/calib" --progress=false
  "$bin" calibrate-kappa --velocities "$d/calib/velocities/boreas-sim-calib.csv" \
    --gt "$d/seq/boreas-sim-calib" --out "$d/kappa.yaml" | tee "$d/kappa.txt"
  "$bin" run --sequence "$d/seq/boreas-sim-test" --out "$d/test" --config "$d/kappa.yaml" \
    --progress=false
}

if [ ! -f "$traj" ]; then
  echo "3dro_results: $traj not found: experiment B needs ../shared beside the project" >&2
fi
(
  calibrate_and_test routes "--route hills --seed 11" "--route tour --seed 12"
  if [ -f "$traj" ]; then
    calibrate_and_test real_tilt034 \
      "--trajectory $traj --start_s 60 --duration_s 300 --tilt_deg 0.34 --seed 21" \
      "--trajectory $traj --start_s 420 --duration_s 300 --tilt_deg 0.34 --seed 22"
  fi
) > "$out/stream1.log" 2>&1 &
p1=$!
(
  if [ -f "$traj" ]; then
    calibrate_and_test real_own_frame \
      "--trajectory $traj --start_s 60 --duration_s 300 --seed 21" \
      "--trajectory $traj --start_s 420 --duration_s 300 --seed 22"
  fi
) > "$out/stream2.log" 2>&1 &
p2=$!
status=0
wait $p1 || status=1
wait $p2 || status=1
for name in routes real_own_frame real_tilt034; do
  [ -f "$out/$name/test/report.md" ] || continue
  echo "==== $name"
  cat "$out/$name/kappa.txt"
  cat "$out/$name/test/report.md"
done
[ $status -eq 0 ] || echo "3dro_results: a run failed; see $out/stream*.log" >&2
exit $status
