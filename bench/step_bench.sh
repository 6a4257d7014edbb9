#!/usr/bin/env bash
# The time step's benchmark (docs/performance.md, "The time step at the machine's limit"): two dati
# binaries, a reference (e.g. an earlier commit's build) and the one under test, run side by side on
# the same cases, alternating (reference, new, reference, new, ...), each case RUNS times per binary;
# prints a markdown table of the medians and the ratios new / reference. Run on purpose, on a quiet
# machine (nothing else running): the figures are wall times.
#
#   bash bench/step_bench.sh REFERENCE_DATI NEW_DATI [RUNS (default 5)] [WORK_DIR]
#
# A reference binary of an earlier commit C: git worktree add /tmp/dati-ref C && cd /tmp/dati-ref &&
# cmake --preset release && cmake --build build/release --target dati -j2.
#
# The cases:
#   rose      `dati run --track.sleepers=180 --time.duration=1` (1 078 DOFs, 10 000 steps of 0.1 ms,
#             one half car: the size of ROSE's model), process wall time, HDF5 file written
#   default   `dati run` on the embedded default input, process wall time, HDF5 file written
#   long-line examples/long-line.ini (10 km) from t = 1 s to t = 3 s: wall(duration 3 s) minus
#             wall(duration 1 s), over the 20 000 steps between (start, factorization and the start
#             transient cancel), per step
#   study     16 default cases (each its own pad stiffness) by `dati study run DIR --jobs 2`, against
#             the same 16 inputs run one by one by `dati run` (the reference binary's and the new one's)
# Both binaries run with the same environment (OPENBLAS_NUM_THREADS unset: dati keeps its BLAS on one
# thread itself) and write to WORK_DIR (default: a fresh directory in /var/tmp, removed at the end).
# Every result file of the new binary is compared with the reference's by `dati compare --rtol 1e-12`
# and for the same bits (--rtol 0 --atol 0).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
ref="$(realpath "${1:?usage: step_bench.sh REFERENCE_DATI NEW_DATI [RUNS] [WORK_DIR]}")"
new="$(realpath "${2:?usage: step_bench.sh REFERENCE_DATI NEW_DATI [RUNS] [WORK_DIR]}")"
runs="${3:-5}"
work="${4:-}"
if [ -z "$work" ]; then
  work="$(mktemp -d /var/tmp/dati-step-bench-XXXXXX)"
  trap 'rm -rf "$work"' EXIT
fi
mkdir -p "$work"
cd "$work"
unset OPENBLAS_NUM_THREADS GOTO_NUM_THREADS OMP_NUM_THREADS

now() { date +%s.%N; }
# wall BINARY ARGS...: seconds of one process
wall() {
  local start end
  start=$(now)
  "$@" > /dev/null 2>&1
  end=$(now)
  python3 -c "print(f'{$end - $start:.6f}')"
}

long_line="$here/examples/long-line.ini"
declare -A times  # times[case,binary] = "t1 t2 ..."
record() { times[$1,$2]="${times[$1,$2]:-} $3"; }

study_inputs() {  # 16 inputs with pad stiffness 239.0 .. 240.5 MN/m (no two the same run)
  mkdir -p cases
  for k in $(seq 0 15); do
    printf '[pad]\nstiffness = %s\n[output]\nfile = case-%02d.h5\n' "$(python3 -c "print(239e6 + $k * 1e5)")" "$k" \
      > "cases/case-$k.ini"
  done
  cat > study.ini <<'INI'
[study]
name = bench
[grid]
pad.stiffness = 239e6:240.5e6:1e5
INI
}
study_inputs

sequential() {  # BINARY: the 16 cases one by one
  local start end
  start=$(now)
  for k in $(seq 0 15); do (cd cases && "$1" run "case-$k.ini" --quiet > /dev/null 2>&1); done
  end=$(now)
  python3 -c "print(f'{$end - $start:.6f}')"
}
parallel_study() {  # BINARY: the 16 cases as a study on 2 processes (planning not timed)
  rm -rf study
  "$1" study plan study.ini -o study > /dev/null
  sync
  local start end
  start=$(now)
  "$1" study run study --jobs 2 > /dev/null 2>&1
  end=$(now)
  python3 -c "print(f'{$end - $start:.6f}')"
}

for run in $(seq 1 "$runs"); do
  echo "run $run of $runs" >&2
  for binary in ref new; do
    dati="$ref"
    [ "$binary" = new ] && dati="$new"
    record rose "$binary" "$(wall "$dati" run --track.sleepers=180 --time.duration=1 --output.file="rose-$binary.h5" --quiet)"
    record default "$binary" "$(wall "$dati" run --output.file="default-$binary.h5" --quiet)"
    short=$(wall "$dati" run "$long_line" --time.duration=1 --output.file="long1-$binary.h5" --quiet)
    long=$(wall "$dati" run "$long_line" --time.duration=3 --output.file="long3-$binary.h5" --quiet)
    record long_line "$binary" "$(python3 -c "print(f'{($long - $short) / 20000:.9f}')")"
    record sequential "$binary" "$(sequential "$dati")"
    record study "$binary" "$(parallel_study "$dati")"
  done
done

same=yes
bitwise=yes
for file in rose default long1 long3; do
  if ! "$new" compare "$file-ref.h5" "$file-new.h5" --rtol 1e-12 > "compare-$file.txt" 2>&1; then
    same=no
    echo "$file: the new binary's results differ from the reference's beyond 1e-12:" >&2
    cat "compare-$file.txt" >&2
  fi
  "$new" compare "$file-ref.h5" "$file-new.h5" --rtol 0 --atol 0 > /dev/null 2>&1 || bitwise=no
done

python3 - "$runs" "$same" "$bitwise" <<PY
import statistics, sys
runs, same, bitwise = sys.argv[1], sys.argv[2], sys.argv[3]
t = {}
$(for key in "${!times[@]}"; do echo "t['$key'] = [float(x) for x in '${times[$key]}'.split()]"; done)
m = {k: statistics.median(v) for k, v in t.items()}
def row(name, key, unit, scale, target):
    r, n = m[key + ',ref'], m[key + ',new']
    spread = lambda v: f"{min(v) * scale:.3g}–{max(v) * scale:.3g}"
    print(f"| {name} | {r * scale:.4g} {unit} ({spread(t[key + ',ref'])}) | {n * scale:.4g} {unit} "
          f"({spread(t[key + ',new'])}) | {n / r:.3f} | {target} |")
print(f"Medians of {runs} runs per binary, alternating; results of the new binary within 1e-12 of the "
      f"reference's (dati compare --rtol 1e-12): {same}; the same bits (--rtol 0 --atol 0): {bitwise}\n")
print("| case | reference | new | new / reference | target |")
print("|---|---|---|---|---|")
row("ROSE size (1 078 DOFs, 10 000 steps), wall", "rose", "s", 1, "≤ 0.4")
row("default case (\`dati run\`), wall", "default", "s", 1, "≤ 0.65")
row("10 km long line, per step (t = 1 … 3 s)", "long_line", "µs", 1e6, "≤ 0.5")
row("16 default cases one by one (\`dati run\` each), wall", "sequential", "s", 1, "")
row("the same 16 as a study, \`--jobs 2\`, wall", "study", "s", 1, "")
s_new, q_ref, q_new = m['study,new'], m['sequential,ref'], m['sequential,new']
print(f"| study on 2 processes (new) / 16 one by one (reference) | | | {s_new / q_ref:.3f} | ≤ 0.55 |")
print(f"| study on 2 processes (new) / 16 one by one (new) | | | {s_new / q_new:.3f} | |")
PY
