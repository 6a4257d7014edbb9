#!/usr/bin/env bash
# The whole time step against its floor, measured in the same minute (docs/performance.md, "The time
# step at the machine's limit"): the machine's rates (bench/machine_floor, pinned to one core), then
# per case the wall time of a step of `dati run` (the difference of two runs of different durations
# over the steps between, so that start, setup, factorization and the file's opening cancel; the
# series' chunks, their checksums and the envelopes are in it), then step_floor at those rates with
# the run's own mean window and reach (its JSON summary). Prints a markdown table. Run on purpose,
# on an otherwise idle machine.
#
#   bash bench/step_against_floor.sh DATI [RUNS (default 7)] [BENCH_DIR]
#
# BENCH_DIR holds machine_floor and step_floor (default: DATI's directory's bench/, where the bench
# preset puts them: cmake --preset bench && cmake --build build/bench -j2, then DATI =
# build/bench/dati). The cases:
#   rose      --track.sleepers=180 (1 078 DOFs, one half car), t = 0.2 s to 1 s (8 000 steps)
#   default   the embedded default input (598 DOFs), t = 0.05 s to 0.6 s (5 500 steps)
#   long-line examples/long-line.ini (10 km), t = 1 s to 3 s (20 000 steps)
# Each duration runs RUNS times, alternating; the medians are taken. The floor's window is the mean
# window of the steps between the two durations (from the two summaries).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
dati="$(realpath "${1:?usage: step_against_floor.sh DATI [RUNS] [BENCH_DIR]}")"
runs="${2:-7}"
bench="${3:-$(dirname "$dati")/bench}"
for tool in machine_floor step_floor; do
  [ -x "$bench/$tool" ] || { echo "step_against_floor.sh: $bench/$tool not found (build the bench targets)" >&2; exit 2; }
done
# The runs write their files to memory (tmpfs) unless STEP_FLOOR_DIR names another directory: a
# run ends with an fsync of its result file, whose time grows with the file (3.6 ms for the default
# case's 3 MB on this VM's disk) and would count in the difference of the two runs as if it were
# the steps' — the floor is the processor's and its caches', not the disk's.
if [ -z "${STEP_FLOOR_DIR:-}" ]; then
  STEP_FLOOR_DIR=/var/tmp
  [ -d /dev/shm ] && [ -w /dev/shm ] && STEP_FLOOR_DIR=/dev/shm
fi
work="$(mktemp -d "$STEP_FLOOR_DIR/dati-step-floor-XXXXXX")"
trap 'rm -rf "$work"' EXIT
cd "$work"
unset OPENBLAS_NUM_THREADS GOTO_NUM_THREADS OMP_NUM_THREADS
pin=()
command -v taskset >/dev/null && pin=(taskset -c 0)

"${pin[@]}" "$bench/machine_floor" --json >rates.json
read -r bandwidth latency gflops < <(python3 - rates.json <<'PY'
import json, sys
figures = json.load(open(sys.argv[1]))["figures"]
def best(name, size=None):
    return next(f["best"] for f in figures
                if f["name"].startswith(name) and (size is None or f.get("working_set_bytes") == size))
print(best("read (sum)", 262144), best("dependent multiply-add latency"), best("SSE2"))
PY
)

# per_step NAME D1 D2 ARGS...: the median wall times of the two durations, then a line
# "NAME us_per_step mean_window reach" into steps.txt.
per_step() {
  local name=$1 d1=$2 d2=$3
  shift 3
  local t1=() t2=()
  for _ in $(seq "$runs"); do
    for d in "$d1" "$d2"; do
      local start end
      start=$(date +%s%N)
      "$dati" run "$@" --time.duration="$d" --quiet --output.file="$name-$d.h5" \
        --output.summary="$name-$d.json" >/dev/null
      end=$(date +%s%N)
      if [ "$d" = "$d1" ]; then t1+=($((end - start))); else t2+=($((end - start))); fi
    done
  done
  python3 - "$name" "${t1[*]}" "${t2[*]}" "$name-$d1.json" "$name-$d2.json" >>steps.txt <<'PY'
import json, statistics, sys
name, t1, t2 = sys.argv[1:4]
s1, s2 = (json.load(open(f)) for f in sys.argv[4:6])
steps = s2["steps"] - s1["steps"]
us = (statistics.median(map(int, t2.split())) - statistics.median(map(int, t1.split()))) / 1e3 / steps
# The mean window of the steps between the two durations.
window = (s2["window"]["mean_dofs"] * s2["steps"] - s1["window"]["mean_dofs"] * s1["steps"]) / steps
print(name, f"{us:.3f}", f"{window:.1f}", s2["window"]["reach_dofs"])
PY
}

: >steps.txt
per_step rose 0.2 1.0 --track.sleepers=180
per_step default 0.05 0.6
per_step long-line 1 3 "$here/examples/long-line.ini"

echo "Rates (machine_floor, best of 7): read 256 KiB $bandwidth GB/s, dependent multiply-add $latency ns, SSE2 $gflops GFlop/s; $runs runs a duration; files in $STEP_FLOOR_DIR."
echo
echo "| case | mean window (DOFs) | kernels' floor (chain + advance) | whole step's floor (+ rest) | step measured | / kernels' floor | / whole step's floor |"
echo "|---|---:|---:|---:|---:|---:|---:|"
while read -r name us window reach; do
  case_args=()
  [ "$name" = rose ] && case_args=(--track.sleepers=180)
  [ "$name" = long-line ] && case_args=("$here/examples/long-line.ini")
  "$bench/step_floor" "${case_args[@]}" --window="$window" --reach="$reach" --bandwidth-gbs="$bandwidth" \
    --gflops="$gflops" --latency-ns="$latency" >"floor-$name.json"
  python3 - "$name" "$us" "$window" "floor-$name.json" <<'PY'
import json, sys
name, us, window, floor = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), json.load(open(sys.argv[4]))
kernels, whole = floor["step_floor_us"], floor["whole_step_floor_us"]
print(f"| {name} | {window:.0f} | {kernels:.2f} µs ({floor['substitution_floor_us']:.2f} + {floor['advance_floor_us']:.2f}) "
      f"| {whole:.2f} µs (+ {floor['rest_floor_us']:.2f}) | {us:.2f} µs | {us / kernels:.2f}× | {us / whole:.2f}× |")
PY
done <steps.txt
