#!/usr/bin/env bash
# The long-track benchmark, end to end: configure and build long_track_bench with the
# `bench` CMake preset, run every case in its own process, one after the other (nice -n 10: the
# machine has 2 cores shared with other work), collect the JSON lines in
# bench/results/long_track-<date>.jsonl and print a markdown table on stdout (progress on stderr).
# docs/performance.md, "Long tracks", was made with it.
#
# usage: bench/run_long_track_bench.sh [--quick] [--build-dir=DIR] [--scratch-dir=DIR]
#                                      [--passage-max-steps=N] [--full-max-steps=N] [--results=FILE]
#                                      [-- more long_track_bench arguments for every case]
#   --quick               1 km and 10 km only, 2000 steps each, and the windowed-vs-full comparison
#                         on a 0.2 km whole passage: a smoke check (< 2 min once built)
#   --build-dir           default: the preset's binaryDir (build/bench)
#   --scratch-dir         the out-of-core scratch directory (default /var/tmp; must be a real disk,
#                         not tmpfs)
#   --passage-max-steps=N stop the "whole passage" cases longer than 1 km after N steps (default 0:
#                         whole passage; the 1 km cases always run their whole passage); the table
#                         then extrapolates them to the whole passage and says so. For code whose
#                         passage costs O(length^2) (before the windowed step).
#   --full-max-steps=N    steps of the full-solve (window_tolerance = 0) cases at 10 and 100 km
#                         (default 2000), extrapolated to the whole passage in the table
#   --results=FILE        the JSONL file (default bench/results/long_track-<UTC date>.jsonl; a
#                         -<time> suffix is added if it exists)
#   -- ARGS               passed to every case, e.g. -- --set=rail.damping_ratio_1=0.01
#                         --set=rail.damping_ratio_2=0.01 (a damped rail), or -- --set=time.newmark_gamma=0.505
#                         --set=time.newmark_beta=0.25250625 (the paper's rail with a rule that damps the
#                         unresolved modes): docs/dynamics.md section 10
#
# The cases (frontal out of core = --memory-budget=32M with the scratch directory above):
#   smooth and FRA class 4, 1 / 10 / 100 km, frontal out of core, windowed step, whole passage;
#   smooth frontal in core 1 km and 10 km; smooth band 1 km (windowed, whole passage);
#   smooth frontal out of core, full solve: 1 km whole passage, 10 km and 100 km --full-max-steps;
#   the comparison, smooth and FRA 4 at 1 km (0.2 km with --quick), whole passage: windowed vs full
#   solve, probe / contact-force histories and envelopes (long_track_bench --compare-*: per
#   quantity max |a - b| / peak |a|), runs of their own because writing the CSVs costs time.
# Exit status: 0 every case completed; 1 a case or a comparison failed (the others still ran).
set -euo pipefail

source_dir=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build_dir=""
scratch_dir=/var/tmp
quick=0
passage_max_steps=0
full_max_steps=2000
results=""
extra=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --quick) quick=1 ;;
    --build-dir=*) build_dir=${1#*=} ;;
    --scratch-dir=*) scratch_dir=${1#*=} ;;
    --passage-max-steps=*) passage_max_steps=${1#*=} ;;
    --full-max-steps=*) full_max_steps=${1#*=} ;;
    --results=*) results=${1#*=} ;;
    --) shift; extra=("$@"); break ;;
    *) echo "run_long_track_bench.sh: unknown argument '$1' (see the header of this script)" >&2; exit 1 ;;
  esac
  shift
done

source "$source_dir/bench/build_bench.sh"
build_bench long_track_bench 10
bench=$build_dir/bench/long_track_bench

mkdir -p "$scratch_dir"
scratch_dir=$(realpath "$scratch_dir")
if [[ $(stat -f -c %T "$scratch_dir") == tmpfs ]]; then
  echo "run_long_track_bench.sh: --scratch-dir=$scratch_dir is on tmpfs (memory, not disk)" >&2
  exit 1
fi
csv_dir=$(mktemp -d "$scratch_dir/long_track_bench.XXXXXX")
trap 'rm -rf "$csv_dir"' EXIT

if [[ -z "$results" ]]; then
  mkdir -p "$source_dir/bench/results"
  results=$source_dir/bench/results/long_track-$(date -u +%Y-%m-%d).jsonl
  [[ -e "$results" ]] && results=${results%.jsonl}-$(date -u +%H%M%S).jsonl
fi
: > "$results"

# Single-threaded cases: without this, OpenBLAS (linked through CHOLMOD) starts a worker thread at
# its first call in the set-up, which then spins for ~60 ms and shows in the loop's CPU time.
export OPENBLAS_NUM_THREADS=1
failures=0
# run_case LABEL ARGS...: one case in its own process; its JSON line appended to the results.
run_case() {
  local label=$1
  shift
  echo "[$(date -u +%H:%M:%S)] $label: long_track_bench $* ${extra[*]}" >&2
  local line
  if line=$(nice -n 10 "$bench" --label="$label" "$@" "${extra[@]}"); then
    echo "$line" >> "$results"
  else
    local status=$?
    echo "run_long_track_bench.sh: '$label' failed (exit $status)" >&2
    [[ -n "$line" ]] && echo "$line" >> "$results"
    failures=$((failures + 1))
  fi
}
# compare KIND A B LABEL: a comparison line appended to the results.
compare() {
  local line
  if line=$("$bench" --compare-"$1"="$2,$3" --label="$4"); then
    echo "$line" >> "$results"
  else
    echo "run_long_track_bench.sh: comparison '$4' failed" >&2
    failures=$((failures + 1))
  fi
}

ooc=(--solver=frontal --memory-budget=32M --scratch-dir="$scratch_dir")
if [[ $quick == 1 ]]; then
  lengths=(1 10)
  passage_max_steps=2000
  full_lengths=(1 10)
  compare_km=0.2
else
  lengths=(1 10 100)
  full_lengths=(10 100)
  compare_km=1
fi
# passage KM: sets steps_args to the steps option of a "whole passage" case of KM km.
passage() {
  steps_args=()
  if [[ $passage_max_steps -gt 0 && ($quick == 1 || $1 != 1) ]]; then steps_args=(--max-steps="$passage_max_steps"); fi
}

started=$(date -u +"%Y-%m-%d %H:%M UTC")
load_start=$(cut -d' ' -f1-3 /proc/loadavg)

for irregularity in none fra4; do
  name=$([[ $irregularity == none ]] && echo smooth || echo "FRA 4")
  for km in "${lengths[@]}"; do
    passage "$km"
    run_case "$name $km km, frontal out of core, windowed" --length-km="$km" --irregularity="$irregularity" \
      "${ooc[@]}" "${steps_args[@]}"
  done
done
for km in 1 10; do
  passage "$km"
  run_case "smooth $km km, frontal in core, windowed" --length-km="$km" --solver=frontal --memory-budget=0 \
    "${steps_args[@]}"
done
passage 1
run_case "smooth 1 km, band, windowed" --length-km=1 --solver=band "${steps_args[@]}"
if [[ $quick == 0 ]]; then
  run_case "smooth 1 km, frontal out of core, full solve" --length-km=1 --window-tolerance=0 "${ooc[@]}"
fi
for km in "${full_lengths[@]}"; do
  run_case "smooth $km km, frontal out of core, full solve" --length-km="$km" --window-tolerance=0 "${ooc[@]}" \
    --max-steps="$full_max_steps"
done

# Windowed vs full solve, whole passage, probe / contact-force histories and envelopes.
for irregularity in none fra4; do
  name=$([[ $irregularity == none ]] && echo smooth || echo "FRA 4")
  for tolerance in 1e-12 0; do
    run_case "$name $compare_km km, frontal out of core, tolerance $tolerance, CSV written" \
      --length-km="$compare_km" --irregularity="$irregularity" --window-tolerance="$tolerance" "${ooc[@]}" \
      --probe-csv="$csv_dir/$irregularity-$tolerance-probes.csv" \
      --envelopes-csv="$csv_dir/$irregularity-$tolerance-envelopes.csv"
  done
  compare probes "$csv_dir/$irregularity-1e-12-probes.csv" "$csv_dir/$irregularity-0-probes.csv" \
    "$name $compare_km km: probes and contact forces, windowed vs full solve"
  compare envelopes "$csv_dir/$irregularity-1e-12-envelopes.csv" "$csv_dir/$irregularity-0-envelopes.csv" \
    "$name $compare_km km: envelopes, windowed vs full solve"
done

cpu=$(lscpu | sed -n 's/^Model name: *//p' | head -1)
commit=$(git -C "$source_dir" rev-parse --short=12 HEAD 2>/dev/null || echo unknown)
echo "## Long-track benchmark, $started"
echo
echo "- Machine: $cpu, $(nproc) cores, $(awk '/MemTotal/ {printf "%.1f GiB", $2 / 1048576}' /proc/meminfo);" \
  "scratch $scratch_dir on $(df -T "$scratch_dir" | awk 'NR == 2 {print $1 " (" $2 ")"}')"
echo "- Source: commit $commit ($(git -C "$source_dir" status --porcelain 2>/dev/null | wc -l) uncommitted paths)"
echo "- Load average at the start: $load_start; at the end: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "- Results: ${results#"$source_dir"/}"
[[ ${#extra[@]} -gt 0 ]] && echo "- Every case with: ${extra[*]}"
echo
"$bench" --table="$results"
[[ $failures -eq 0 ]] || { echo "run_long_track_bench.sh: $failures case(s) failed" >&2; exit 1; }
