#!/bin/sh
# Stand-in for `threedro run` in the batch tests: the same CLI contract (--sequence=DIR,
# --out=DIR, other flags ignored), outputs laid out as run lays them out, and content that
# depends only on the sequence, so equal runs give equal bytes. Behaviour switches are files in
# the sequence folder:
#   FAIL    print an error naming a scan and exit 2      CRASH   die by SIGSEGV
#   SLEEP   write half the outputs, then wait (content: tenths of a second), then finish
#   EMPTY   exit 0 without writing anything
# With $FAKE_RUN_STATE set, each start appends a line to $FAKE_RUN_STATE/<seq>.runs and the
# process id is written to $FAKE_RUN_STATE/<seq>.pid once half the outputs exist.
set -eu
seq_dir=""
out=""
for a in "$@"; do
  case "$a" in
    --sequence=*) seq_dir=${a#--sequence=} ;;
    --out=*) out=${a#--out=} ;;
  esac
done
[ -n "$seq_dir" ] && [ -n "$out" ] || { echo "fake run: --sequence and --out are required" >&2; exit 2; }
name=$(basename "$seq_dir")
echo "fake run: $name ($*)"
state=${FAKE_RUN_STATE:-}
[ -n "$state" ] && echo run >>"$state/$name.runs"
if [ -e "$seq_dir/FAIL" ]; then
  echo "fake run: $seq_dir/radar/0002.png: corrupt PNG (bad CRC)" >&2
  exit 2
fi
[ -e "$seq_dir/CRASH" ] && kill -SEGV $$
[ -e "$seq_dir/EMPTY" ] && exit 0
mkdir -p "$out/velocities" "$out/odometry_se2" "$out/odometry" "$out/odometry_no_vz"
ls "$seq_dir/radar" | sed 's/\.png$//' | awk '{print $1 ",0,0,1.5,0,0"}' >"$out/velocities/$name.csv"
ls "$seq_dir/radar" | sed 's/\.png$//' | awk '{print $1 " 1 0 0 0 0 1 0 0 0 0 1 0"}' >"$out/odometry_se2/$name.txt"
if [ -e "$seq_dir/SLEEP" ]; then
  [ -n "$state" ] && echo $$ >"$state/$name.pid"
  n=$(cat "$seq_dir/SLEEP")
  i=0
  # Short sleeps, so a killed stand-in leaves no long-lived child behind.
  while [ "$i" -lt "$n" ]; do sleep 0.1; i=$((i + 1)); done
fi
cp "$out/odometry_se2/$name.txt" "$out/odometry/$name.txt"
cp "$out/odometry_se2/$name.txt" "$out/odometry_no_vz/$name.txt"
printf 'sequence,route,variant,mode,t_err_percent,r_err_deg_per_100m,num_segments\n%s,r,dro,se2,1,1,1\n' "$name" >"$out/metrics.csv"
printf '# run report: %s\n\nscans: %s\n' "$name" "$(ls "$seq_dir/radar" | wc -l)" >"$out/report.md"
echo "fake run: $name done"
