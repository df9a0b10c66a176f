#!/usr/bin/env bash
# Compares two threedro binaries on one sequence in interleaved rounds (A, B, A, B, ...), so that
# a machine whose speed drifts by 10-20 % within minutes affects both alike, and prints each
# round's total median per scan, the medians over the rounds and the round-by-round differences.
#   scripts/bench_pairs.sh BIN_A BIN_B SEQDIR [ROUNDS=5] [THREADS=1] [OUTDIR]
# Each round's full `threedro bench` report is kept in OUTDIR (default: a new temporary folder).
# More bench flags for both binaries (e.g. --bench_max_scans 60) go in BENCH_ARGS.
set -euo pipefail
if [[ $# -lt 3 ]]; then
  sed -n '2,7p' "$0" | sed 's/^# \{0,1\}//'
  exit 2
fi
a=$1 b=$2 seq=$3 rounds=${4:-5} threads=${5:-1}
out=${6:-$(mktemp -d /tmp/bench_pairs.XXXXXX)}
for bin in "$a" "$b"; do
  [[ -x $bin ]] || { echo "bench_pairs: $bin is not an executable" >&2; exit 2; }
done
[[ -d $seq ]] || { echo "bench_pairs: $seq is not a sequence folder" >&2; exit 2; }
mkdir -p "$out"
total() { awk '$1 == "total" { print $2 }' "$1"; }
ta=() tb=()
for ((r = 1; r <= rounds; ++r)); do
  for side in A B; do
    bin=$a
    [[ $side == B ]] && bin=$b
    report="$out/${side}_r$r.txt"
    # shellcheck disable=SC2086 # BENCH_ARGS is a list of flags
    if ! "$bin" bench --sequence "$seq" --threads "$threads" ${BENCH_ARGS:-} > "$report" 2>&1; then
      echo "bench_pairs: $bin failed in round $r (report: $report)" >&2
      exit 1
    fi
  done
  ta+=("$(total "$out/A_r$r.txt")")
  tb+=("$(total "$out/B_r$r.txt")")
  echo "round $r: A ${ta[-1]} ms, B ${tb[-1]} ms"
done
median() { printf '%s\n' "$@" | sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
diffs=()
for ((r = 0; r < rounds; ++r)); do
  diffs+=("$(awk -v x="${tb[r]}" -v y="${ta[r]}" 'BEGIN { printf "%.2f", x - y }')")
done
echo "median total per scan ($threads thread(s)): A $(median "${ta[@]}") ms, B $(median "${tb[@]}") ms"
echo "B - A per round: ${diffs[*]} ms (median $(median "${diffs[@]}"))"
echo "reports: $out"
