#!/usr/bin/env bash
# threedro beside the DRO reference (utiasASRL/dro) on the same Boreas-RT sequences, in one table:
# planar velocity RMSE judged at mid-scan, the largest per-scan planar velocity error, SE(2) and
# SE(3) KITTI drift (threedro evaluate, the official metric), and CPU seconds per scan (user +
# system time of the whole run over its scans: both run on one thread, and CPU time is what a
# shared machine's load does not inflate).
#
#   DRO_SRC=/path/to/unpacked/utiasASRL-dro scripts/compare_reference.sh SEQ...
#
# SEQ: Boreas-RT sequence folders named like boreas-YYYY-MM-DD-HH-MM, e.g. written by
# `threedro simulate --out DIR`. The reference is not part of this project: fetch and unpack it
# yourself and point DRO_SRC at it. It needs Debian's python3-torch, python3-torchvision,
# python3-opencv, python3-numpy, python3-scipy, python3-sklearn, python3-pandas, python3-yaml and
# python3-matplotlib (checked; the Boreas devkit it imports is replaced by the stand-in
# scripts/dro_reference/pyboreas).
#
# Environment:
#   DRO_SRC        the reference's source tree (required)
#   BUILD          threedro build folder (default: build)
#   PYTHON         interpreter with the reference's modules (default: /usr/bin/python3)
#   REF_MODES      reference configurations to run: gd and/or d (default: gd)
#   THREEDRO_MODE  threedro's mode (default: dro-gd)
#   REF_SEED       auto: when the first scan's ground-truth speed exceeds 0.75 m/s (below which the
#                  reference zeroes its initial state), the reference starts from the ground
#                  truth's first planar velocity, since it cannot leave 0 at speed; off: never
#   CACHE          reference outputs (default: ${XDG_CACHE_HOME:-$HOME/.cache}/threedro/reference),
#                  one folder per hash of the scan and IMU files, the reference's files, its
#                  rendered config (less the data path), the seed and this script's patch steps;
#                  only a case whose hash changed runs again
#   LATERAL_BIAS   zero (default): the reference's lateral Doppler bias prior and its online
#                  estimate off, and threedro's vy_bias_prior 0, for a radar without that bias (the
#                  default simulation); config: both keep their configuration's (the reference's
#                  0.11 m/s prior and online estimate, data/config/boreas_rt.yaml's 0.11 m/s
#                  prior), for a radar that has it (real, or simulated with --sensor_errors
#                  dataset); prior: as config, but the reference's online estimate off (it takes
#                  the lateral velocity of the axle frame its estimation: T_axle_radar describes,
#                  Boreas-RT's 2 deg radar yaw, as zero: on a car without that yaw it walks away)
#   WORK           keep threedro's runs and the evaluations here (default: a temporary folder)
#   CACHED_ONLY=1  run no reference: a case without cached outputs gets a "not run" row
#
# Compatibility steps, applied to a scratch copy of DRO_SRC at run time (never to DRO_SRC):
# - torch 1.13 (Debian 12) indexes only with int64 tensors: `.int()` casts become `.long()`;
# - the seed above, read from DRO_SEED_V, is set as the estimator's initial state.
# The reference reads the sequence through a view whose imu/dmu_imu.csv has wz replaced by the rate
# about the radar's z (down) axis from the calibration: the reference takes wz as that rate and reads
# no calibration, and the simulator mounts its DMU z up, which fed it the yaw with the wrong sign
# (its SE(2) drift read 22 %, its trajectory mirrored). Its doppler: max_range is capped at the
# scans' last bin, less the columns it drops for its range offset (it fails on shorter scans).
# The reference runs with display and verbose output off, one thread, under nice. With
# LATERAL_BIAS=zero its lateral Doppler bias prior (0.11 m/s, the real radar's) and its online
# estimate are off, as threedro's prior is, because the default simulated radar has none.
# Prints the Markdown table to stdout; exits non-zero, saying what is missing, when anything is.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
helper="$root/scripts/dro_reference/reference_io.py"
build="${BUILD:-$root/build}"
bin="$build/bin/threedro"
py="${PYTHON:-/usr/bin/python3}"
modes="${REF_MODES:-gd}"
tmode="${THREEDRO_MODE:-dro-gd}"
lateral="${LATERAL_BIAS:-zero}"
seed_mode="${REF_SEED:-auto}"
cache="${CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/threedro/reference}"
patch_version="long-index-1;seed-1;radar-yaw-dmu-1;range-cap-1"

die() {
  echo "compare_reference: $*" >&2
  exit 2
}
[[ $# -ge 1 ]] || { sed -n '2,16p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }

missing=()
[[ -n "${DRO_SRC:-}" ]] || missing+=("DRO_SRC is not set (point it at an unpacked utiasASRL/dro)")
if [[ -n "${DRO_SRC:-}" ]]; then
  for f in radar_gp_state_estimation.py gp_doppler.py motion_models.py utils.py; do
    [[ -f "$DRO_SRC/$f" ]] || missing+=("$DRO_SRC/$f not found (not a utiasASRL/dro tree?)")
  done
  for m in $modes; do
    [[ -f "$DRO_SRC/config_dro_$m.yaml" ]] || missing+=("$DRO_SRC/config_dro_$m.yaml not found")
  done
fi
[[ -x "$bin" ]] || missing+=("$bin not built (cmake --build $build --target threedro)")
[[ -x "$py" ]] || missing+=("$py not found (set PYTHON)")
for s in "$@"; do
  for f in radar applanix/radar_poses.csv imu/dmu_imu.csv calib/T_radar_lidar.txt calib/T_applanix_lidar.txt calib/T_applanix_dmu.txt; do
    [[ -e "$s/$f" ]] || missing+=("$s/$f not found (not a Boreas-RT sequence)")
  done
done
for m in $modes; do
  [[ $m == gd || $m == d ]] || missing+=("REF_MODES: unknown mode '$m' (gd, d)")
done
[[ $seed_mode == auto || $seed_mode == off ]] || missing+=("REF_SEED: '$seed_mode' (auto, off)")
[[ $lateral == zero || $lateral == config || $lateral == prior ]] ||
  missing+=("LATERAL_BIAS: '$lateral' (zero, config, prior)")
if ((${#missing[@]})); then
  printf 'compare_reference: %s\n' "${missing[@]}" >&2
  exit 2
fi

if [[ -n "${WORK:-}" ]]; then
  work="$WORK"
  mkdir -p "$work"
else
  work="$(mktemp -d)"
  trap 'rm -rf "$work"' EXIT
fi

# The reference's identity: its Python files and configs.
ref_hash="$(cd "$DRO_SRC" && sha256sum ./*.py ./*.yaml | sha256sum | cut -c1-16)"
have_modules=""
check_modules() {
  [[ -n $have_modules ]] && return 0
  local out
  if ! out="$("$py" - 2>&1 <<'EOF'
import importlib
need = {"torch": "python3-torch", "torchvision": "python3-torchvision", "cv2": "python3-opencv",
        "numpy": "python3-numpy", "scipy": "python3-scipy", "sklearn": "python3-sklearn",
        "pandas": "python3-pandas", "yaml": "python3-yaml", "matplotlib": "python3-matplotlib"}
miss = []
for mod, pkg in need.items():
    try:
        importlib.import_module(mod)
    except Exception:
        miss.append("%s (Debian %s)" % (mod, pkg))
if miss:
    raise SystemExit("missing: " + ", ".join(miss))
EOF
)"; then
    die "$py cannot run the reference: $out"
  fi
  have_modules=1
}

# Runs "$2"... and writes its user + system CPU seconds (children included) to $1.
cpu_seconds() {
  local file=$1 rc=0
  shift
  local TIMEFORMAT='%3U %3S'
  { time "$@" 2>&3 3>&-; } 3>&2 2> "$file.t" || rc=$?
  awk '{ printf "%.3f\n", $1 + $2 }' "$file.t" > "$file"
  rm -f "$file.t"
  return $rc
}

# Renders the reference's config for one sequence and mode to stdout.
render_config() {
  "$py" - "$DRO_SRC/config_dro_$1.yaml" "$2" "$3" "$lateral" <<'EOF'
import sys, yaml
with open(sys.argv[1]) as f:
    c = yaml.safe_load(f)
c["data"]["multi_sequence"] = False
c["data"]["data_path"] = sys.argv[2]
c["log"].update(display=False, verbose=False, save_images=False)
if sys.argv[4] == "zero":
    c["estimation"]["vy_bias_prior"] = 0.0
    c["estimation"]["estimate_doppler_vy_bias"] = False
elif sys.argv[4] == "prior":
    c["estimation"]["estimate_doppler_vy_bias"] = False
# The reference sizes its Doppler arrays from doppler: max_range and fails on scans that end
# before it: cap it at the scan's last bin, less the columns it drops for a negative
# radar: range_offset and a margin of 5.
import glob, cv2
pngs = sorted(glob.glob(sys.argv[3] + "/radar/*.png"))
if pngs:
    res = 0.04381
    bins = cv2.imread(pngs[0], cv2.IMREAD_GRAYSCALE).shape[1] - 11
    dropped = int(round(max(0.0, -float(c["radar"].get("range_offset", 0.0))) / res))
    c["doppler"]["max_range"] = min(float(c["doppler"]["max_range"]), (bins - dropped - 5) * res)
print(yaml.safe_dump(c, sort_keys=True), end="")
EOF
}

# Runs the reference (mode $1) on sequence $2 into cache folder $3 unless it is there already.
run_reference() {
  local mode=$1 seq=$2 dir=$3 seed=$4 name scratch t0 t1 status
  [[ -f "$dir/done" ]] && return 0
  check_modules
  name="$(basename "$seq")"
  scratch="$(mktemp -d "$work/dro-scratch.XXXXXX")"
  cp "$DRO_SRC"/*.py "$scratch/"
  sed -i 's/\.int()/.long()/g' "$scratch/gp_doppler.py"
  sed -i '1i import os' "$scratch/gp_doppler.py"
  sed -i "s/^\( *\)self.state_init = self.motion_model.getInitialState()$/&\n\1if os.environ.get('DRO_SEED_V'): self.state_init[:2] = torch.tensor([float(x) for x in os.environ['DRO_SEED_V'].split(',')], device=self.device)/" \
    "$scratch/gp_doppler.py"
  grep -q "DRO_SEED_V" "$scratch/gp_doppler.py" ||
    die "$DRO_SRC/gp_doppler.py: no 'self.state_init = self.motion_model.getInitialState()' line to seed"
  [[ $seq != *"'"* ]] || die "$seq: a path with a quote cannot go into the reference's config"
  # The reference sees the sequence through a view whose DMU file has wz as the rate about the
  # radar's z (down) axis (reference_io.py radar-yaw-dmu); the rest are links to the sequence.
  local view="$scratch/data/$name"
  mkdir -p "$view/imu"
  for f in "$seq"/*; do
    [[ $(basename "$f") == imu ]] || ln -s "$f" "$view/$(basename "$f")"
  done
  "$py" "$helper" radar-yaw-dmu "$seq" "$view/imu/dmu_imu.csv" ||
    die "$seq: cannot give the reference its yaw rate (see above)"
  [[ $view != *"'"* ]] || die "$view: a path with a quote cannot go into the reference's config"
  sed "s|'@DATA_PATH@'|'$view'|" "$dir.config.yaml" > "$scratch/config.yaml"
  echo "compare_reference: reference $mode on $name ($(ls "$seq/radar" | wc -l) scans; log $dir.log)" >&2
  t0="$(date +%s.%N)"
  status=0
  cpu_seconds "$dir.cpu" bash -c 'cd "$1" && shift && exec "$@"' - "$scratch" env \
    DRO_SEED_V="$seed" OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 MPLBACKEND=Agg \
    PYTHONPATH="$root/scripts/dro_reference" nice -n 10 "$py" radar_gp_state_estimation.py \
    > "$dir.log" 2>&1 || status=$?
  t1="$(date +%s.%N)"
  if ((status != 0)); then
    tail -n 5 "$dir.log" >&2
    rm -rf "$scratch"
    die "the reference failed ($status) on $seq in mode $mode: see $dir.log"
  fi
  mkdir -p "$dir"
  cp "$scratch/output/$name/other_log/velocity.csv" "$dir/velocity.csv"
  cp "$scratch/output/$name/odometry_result/$name.txt" "$dir/odometry.txt"
  awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f\n", b - a }' > "$dir/wall_s"
  mv "$dir.cpu" "$dir/cpu_s"
  rm -rf "$scratch"
  touch "$dir/done"
}

evaluate() {  # $1 pred se2 dir, $2 velocity dir (or -), $3 gt root, $4 name, $5 mode, $6 out file
  local args=(evaluate --pred "$1" --gt "$3" --sequences "$4" --mode "$5")
  [[ $2 != - ]] && args+=(--velocity "$2")
  if ! "$bin" "${args[@]}" > "$6" 2> "$6.err"; then
    # A run too short for a 100 m segment has no KITTI figure; then judge the velocity alone.
    if [[ $2 != - ]] && "$bin" evaluate --velocity "$2" --gt "$3" --sequences "$4" > "$6" 2>> "$6.err"; then
      return 0
    fi
    : > "$6"
  fi
}

results="$work/results.tsv"
: > "$results"
tnote=""
rnote=""
if [[ $lateral == zero ]]; then
  sed 's/vy_bias_prior: 0.11/vy_bias_prior: 0.0/' "$root/data/config/boreas_rt.yaml" > "$work/threedro.yaml"
  grep -q "vy_bias_prior: 0.0" "$work/threedro.yaml" || die "data/config/boreas_rt.yaml: no vy_bias_prior to zero"
else
  cp "$root/data/config/boreas_rt.yaml" "$work/threedro.yaml"
  tnote="vy_bias_prior $(awk '$1 == "vy_bias_prior:" { print $2; exit }' "$work/threedro.yaml") m/s"
  rnote="its lateral Doppler bias prior and online estimate on"
  [[ $lateral == prior ]] && rnote="its lateral Doppler bias prior on, online estimate off"
fi
case_no=0
for seq in "$@"; do
  seq="$(cd "$seq" && pwd)"
  name="$(basename "$seq")"
  # Sequences of different cases often share a name: each gets its own work folder.
  case_no=$((case_no + 1))
  cw="$work/$case_no"
  gt_root="$(dirname "$seq")"
  data_hash="$(cd "$seq" && sha256sum radar/*.png imu/dmu_imu.csv calib/*.txt | sha256sum | cut -c1-16)"
  seed=""
  note=""
  if [[ $seed_mode == auto ]]; then
    seed="$("$py" "$helper" seed "$seq")"
    if awk -F, -v s="$seed" 'BEGIN { split(s, v, ","); exit !(sqrt(v[1]^2 + v[2]^2) > 0.75) }'; then
      note="seeded with the ground truth's first velocity ($seed m/s)"
    else
      seed=""
    fi
  fi
  # threedro
  tout="$cw/threedro"
  rm -rf "$tout"
  mkdir -p "$cw"
  cpu_seconds "$tout.cpu" "$bin" run --sequence "$seq" --out "$tout" --mode "$tmode" \
    --config "$work/threedro.yaml" --threads 1 --progress=false > "$tout.log" 2>&1 ||
    { cat "$tout.log" >&2; die "threedro run failed on $seq"; }
  nscans="$(ls "$seq/radar" | wc -l)"
  evaluate "$tout/odometry_se2" "$tout/velocities" "$gt_root" "$name" se2 "$tout.se2.txt"
  evaluate "$tout/odometry" - "$gt_root" "$name" se3 "$tout.se3.txt"
  printf '%s\t%s\t%s\t%s\t%s\t%s\n' "$seq" "threedro $tmode" "$tnote" \
    "$(awk -v w="$(cat "$tout.cpu")" -v n="$nscans" 'BEGIN { printf "%.4f", w / n }')" \
    "$tout.se2.txt" "$tout.se3.txt" >> "$results"
  # the reference
  for mode in $modes; do
    mkdir -p "$cache"
    # The sequence's path is filled in at run time: the key is the data's, not its location's.
    cfg="$(render_config "$mode" "@DATA_PATH@" "$seq")" ||
      die "cannot render $DRO_SRC/config_dro_$mode.yaml (does $py have yaml?)"
    key="$( { echo "$data_hash $ref_hash $patch_version seed=$seed"; echo "$cfg"; } | sha256sum | cut -c1-24)"
    dir="$cache/$key"
    echo "$cfg" > "$dir.config.yaml"
    if [[ ${CACHED_ONLY:-0} == 1 && ! -f "$dir/done" ]]; then
      printf '%s\t%s\t%s\t-\t-\t-\n' "$seq" "reference $mode" \
        "not run (CACHED_ONLY=1, nothing cached under $key)" >> "$results"
      continue
    fi
    run_reference "$mode" "$seq" "$dir" "$seed"
    rout="$cw/ref-$mode"
    "$py" "$helper" convert "$seq" "$dir/velocity.csv" "$dir/odometry.txt" "$rout" ||
      die "cannot convert the reference's outputs in $dir"
    evaluate "$rout/odometry_se2" "$rout/velocities" "$gt_root" "$name" se2 "$rout.se2.txt"
    # The reference is planar: its SE(2) poses judged in SE(3), as the 3DRO paper does.
    evaluate "$rout/odometry_se2" - "$gt_root" "$name" se3 "$rout.se3.txt"
    printf '%s\t%s\t%s\t%s\t%s\t%s\n' "$seq" "reference $mode" "${rnote:+$rnote; }${note:+$note; }cache $key" \
      "$(awk -v w="$(cat "$dir/cpu_s")" -v n="$nscans" 'BEGIN { printf "%.4f", w / n }')" \
      "$rout.se2.txt" "$rout.se3.txt" >> "$results"
  done
done
"$py" "$helper" table "$results"
