#!/usr/bin/env bash
# What a support that varies along the line costs: per step and in memory. Builds dati with the
# `release` CMake preset (build/release/dati, or --dati=PATH to use another binary), runs every case in
# its own `dati run` process at nice -n 10 (the machine has 2 cores shared with other work), the cases
# alternated rep by rep, and prints a markdown table on stdout (progress on stderr); the raw numbers go
# to bench/results/varying_support-<UTC date>.txt. docs/performance.md, "A support that varies along
# the line", was made with it. One run takes ~9 minutes once built.
#
# usage: bench/varying_support_bench.sh [--reps=N] [--duration=S] [--memory-reps=N] [--no-memory]
#                                       [--no-callgrind] [--dati=PATH] [--scratch-dir=DIR] [--results=FILE]
#   --reps=N         repetitions of each per-step case (default 5; the table gives medians)
#   --duration=S     time.duration of the per-step runs (default 2.0: 20 000 steps of 1e-4 s)
#   --memory-reps=N  repetitions of each memory case (default 3; medians)
#   --no-memory      skip the 100 km memory cases
#   --no-callgrind   skip the instruction counts (valgrind --tool=callgrind, ~4 min)
#   --dati=PATH      the dati binary (default: build/release/dati, built here)
#   --scratch-dir    the out-of-core scratch directory (default /var/tmp; a real disk, not tmpfs)
#   --results=FILE   the raw numbers (default bench/results/varying_support-<UTC date>.txt; a -<time>
#                    suffix is added if it exists)
#
# Per step: a 1 km track (1819 sleepers), the default ICE2 half car at 160 km/h, dt = 1e-4 s, leading
# wheel starting at x = 390 m (so the car crosses the ramp into the zone), frontal out of core,
# windowed step (the defaults), every 100th step recorded. "uniform" = the default support;
# "transition" = [zone.1] 400 .. 1000 m, ramp_in 10 m, ballast.stiffness 650e6, formation.stiffness
# 1.2e9, plus [field.1] lognormal on ballast.stiffness, cov 0.2, correlation length 3 m, seed 1;
# "transition_damping" = the same plus [field.2] lognormal on ballast.damping (cov 0.2, 3 m, seed 2),
# which enters the step's M, C operators (their per-sleeper correction, solver/sparse_ops.hpp);
# "ga_uniform" and "ga_transition_damping" = those under generalized-alpha, whose step also
# multiplies K and C (each compared with its own uniform case); "transition_spaced" = "transition"
# plus [zone.2] 392 .. 1000 m, sleeper_spacing 0.45 m reached over a 6 m ramp (denser sleepers, so
# more DOFs per metre: the table gives the instructions per step per DOF of the active window too,
# the summary's window.mean_dofs). Each
# repetition runs each case twice, --duration and 0.001 s (10 steps); the time loop's cost per step
# is (long - short) / (steps_long - steps_short), for the wall (the summary's run.wall_s) and for the
# CPU (user + system of the process, /usr/bin/time), so the set-up (static solve, factorization,
# output file) cancels. solve_s / steps (the summary) is given too. On a shared machine the wall and
# CPU times of two runs can differ by 40 % for the same work; so the same four runs are also made once
# under valgrind --tool=callgrind, whose count of instructions executed does not depend on the load:
# instructions per step = (Ir_long - Ir_short) / (steps_long - steps_short).
#
# Memory: a 100 km track (181819 sleepers), 300 steps, frontal out of core in 32 MiB
# (--solver.memory_budget=33554432, scratch in --scratch-dir), Newmark (the default): uniform; one
# field (ballast.stiffness); two fields (ballast.stiffness, pad.stiffness); one field on a damping
# (ballast.damping, which enters the M, C operators of the step); and generalized-alpha (whose step
# also keeps K, C operators): uniform, one field (ballast.stiffness). Each field lognormal, cov 0.2,
# correlation length 3 m; and a spacing zone (40 .. 60 km at 0.45 m, 10 m ramps in and out, the
# same 181819 sleepers: the spacing's column, 8 bytes per sleeper, and one x per 64 sleepers), under Newmark and
# generalized-alpha. Peak RSS = the summary's run.peak_rss_bytes; the table gives
# (RSS_case - RSS_uniform of the same integrator) / sleepers / varied keys in bytes.
# Exit status: 0 every run completed; 1 a run failed.
set -euo pipefail

source_dir=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
reps=5
duration=2.0
memory_reps=3
memory=1
callgrind=1
dati=""
scratch_dir=/var/tmp
results=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --reps=*) reps=${1#*=} ;;
    --duration=*) duration=${1#*=} ;;
    --memory-reps=*) memory_reps=${1#*=} ;;
    --no-memory) memory=0 ;;
    --no-callgrind) callgrind=0 ;;
    --dati=*) dati=${1#*=} ;;
    --scratch-dir=*) scratch_dir=${1#*=} ;;
    --results=*) results=${1#*=} ;;
    *) echo "varying_support_bench.sh: unknown argument '$1' (see the header of this script)" >&2; exit 1 ;;
  esac
  shift
done

if [[ -z "$dati" ]]; then
  (cd "$source_dir" && cmake --preset release >&2)
  nice -n 10 cmake --build "$source_dir/build/release" --target dati -j2 >&2
  dati=$source_dir/build/release/dati
fi
[[ -x "$dati" ]] || { echo "varying_support_bench.sh: $dati is not an executable" >&2; exit 1; }

mkdir -p "$scratch_dir"
scratch_dir=$(realpath "$scratch_dir")
if [[ $(stat -f -c %T "$scratch_dir") == tmpfs ]]; then
  echo "varying_support_bench.sh: --scratch-dir=$scratch_dir is on tmpfs (memory, not disk)" >&2
  exit 1
fi
work=$(mktemp -d "$scratch_dir/varying_support_bench.XXXXXX")
trap 'rm -rf "$work"' EXIT

if [[ -z "$results" ]]; then
  mkdir -p "$source_dir/bench/results"
  results=$source_dir/bench/results/varying_support-$(date -u +%Y-%m-%d).txt
  [[ -e "$results" ]] && results=${results%.txt}-$(date -u +%H%M%S).txt
fi
{
  echo "# varying_support_bench.sh, $(date -u +%Y-%m-%dT%H:%M:%SZ), $(uname -n), $(nproc) cores"
  echo "# dati: $dati ($("$dati" --version 2>/dev/null | head -1 || echo unknown))"
  echo "# commit: $(git -C "$source_dir" rev-parse --short HEAD 2>/dev/null || echo unknown)"
  echo "# load average at start: $(cut -d' ' -f1-3 /proc/loadavg)"
  echo "# columns: group case rep steps wall_s solve_s cpu_s peak_rss_bytes"
  echo "# (callgrind rows: callgrind case duration_s steps instructions window_mean_dofs)"
} > "$results"

common=(--solver.scratch_dir="$work" --output.record_interval=100)
per_step_common=(--track.sleepers=1819 --vehicle.start_position=390)
declare -A case_args
field() {  # field N KEY SEED
  echo "--field.$1.key=$2 --field.$1.distribution=lognormal --field.$1.cov=0.2 --field.$1.correlation_length=3 --field.$1.seed=$3"
}
ga="--time.integrator=generalized-alpha"
case_args[uniform]=""
case_args[transition]="--zone.1.start=400 --zone.1.end=1000 --zone.1.ramp_in=10 --zone.1.ballast.stiffness=650e6 --zone.1.formation.stiffness=1.2e9 --field.1.key=ballast.stiffness --field.1.distribution=lognormal --field.1.cov=0.2 --field.1.correlation_length=3 --field.1.seed=1"
case_args[transition_damping]="${case_args[transition]} $(field 2 ballast.damping 2)"
case_args[ga_uniform]="$ga"
case_args[ga_transition_damping]="$ga ${case_args[transition_damping]}"
case_args[transition_spaced]="${case_args[transition]} --zone.2.start=392 --zone.2.end=1000 --zone.2.ramp_in=6 --zone.2.sleeper_spacing=0.45"
step_cases=(uniform transition transition_damping ga_uniform ga_transition_damping transition_spaced)
case_args[uniform_100km]=""
case_args[one_field]="$(field 1 ballast.stiffness 1)"
case_args[two_fields]="$(field 1 ballast.stiffness 1) $(field 2 pad.stiffness 2)"
case_args[damping_field]="$(field 1 ballast.damping 1)"
case_args[ga_uniform_100km]="$ga"
case_args[ga_one_field]="$ga $(field 1 ballast.stiffness 1)"
spacing_zone="--zone.1.start=40000 --zone.1.end=60000 --zone.1.ramp=10 --zone.1.sleeper_spacing=0.45"
case_args[spacing]="$spacing_zone"
case_args[ga_spacing]="$ga $spacing_zone"
memory_cases=(uniform_100km one_field two_fields damping_field ga_uniform_100km ga_one_field spacing ga_spacing)
memory_common=(--track.sleepers=181819 --time.duration=0.03 --solver.memory_budget=33554432)

failed=0
# run GROUP CASE REP ARGS...: one dati run; appends "GROUP CASE REP steps wall solve cpu rss" to $results.
run() {
  local group=$1 name=$2 rep=$3
  shift 3
  local summary=$work/summary.json timing=$work/time.txt
  rm -f "$summary"
  # shellcheck disable=SC2086  # the case's arguments are words
  if ! nice -n 10 /usr/bin/time -f '%U %S' -o "$timing" "$dati" run --quiet "${common[@]}" "$@" \
      --output.file="$work/run.h5" --output.summary="$summary" > "$work/stdout.txt" 2> "$work/stderr.txt"; then
    echo "varying_support_bench.sh: $group $name rep $rep failed:" >&2
    cat "$work/stderr.txt" >&2
    failed=1
    return
  fi
  local cpu
  cpu=$(awk '{ printf "%.4f", $1 + $2 }' "$timing")
  echo "$group $name $rep $(jq -r '[.steps, .run.wall_s, .run.solve_s] | map(tostring) | join(" ")' "$summary") $cpu $(jq -r '.run.peak_rss_bytes' "$summary")" >> "$results"
  echo "  $group $name rep $rep: $(tail -1 "$results" | cut -d' ' -f4-)" >&2
}

echo "per step: 1 km, $reps reps, duration $duration s and 0.001 s" >&2
for ((rep = 1; rep <= reps; ++rep)); do
  order=("${step_cases[@]}")
  ((rep % 2 == 0)) && mapfile -t order < <(printf '%s\n' "${step_cases[@]}" | tac)
  for name in "${order[@]}"; do
    # shellcheck disable=SC2086
    run step_long "$name" "$rep" "${per_step_common[@]}" --time.duration="$duration" ${case_args[$name]}
    # shellcheck disable=SC2086
    run step_short "$name" "$rep" "${per_step_common[@]}" --time.duration=0.001 ${case_args[$name]}
  done
done
if ((callgrind)); then
  command -v valgrind > /dev/null || { echo "varying_support_bench.sh: valgrind not found (--no-callgrind skips it)" >&2; exit 1; }
  echo "instructions per step: callgrind, 1 km, duration $duration s and 0.001 s" >&2
  for name in "${step_cases[@]}"; do
    for d in "$duration" 0.001; do
      # shellcheck disable=SC2086
      if ! nice -n 10 valgrind --tool=callgrind --callgrind-out-file="$work/callgrind.out" "$dati" run --quiet \
          "${common[@]}" "${per_step_common[@]}" --time.duration="$d" ${case_args[$name]} \
          --output.file="$work/run.h5" --output.summary="$work/summary.json" > "$work/stdout.txt" 2> "$work/stderr.txt"; then
        echo "varying_support_bench.sh: callgrind $name $d failed:" >&2
        cat "$work/stderr.txt" >&2
        failed=1
        continue
      fi
      ir=$(sed -n 's/.*Collected : \([0-9]*\).*/\1/p' "$work/stderr.txt")
      echo "callgrind $name $d $(jq -r '.steps' "$work/summary.json") $ir $(jq -r '.window.mean_dofs // 0' "$work/summary.json")" >> "$results"
      echo "  $(tail -1 "$results")" >&2
    done
  done
fi
if ((memory)); then
  echo "memory: 100 km, $memory_reps reps, 300 steps, frontal out of core in 32 MiB" >&2
  for ((rep = 1; rep <= memory_reps; ++rep)); do
    order=("${memory_cases[@]}")
    ((rep % 2 == 0)) && mapfile -t order < <(printf '%s\n' "${memory_cases[@]}" | tac)
    for name in "${order[@]}"; do
      # shellcheck disable=SC2086
      run memory "$name" "$rep" "${memory_common[@]}" ${case_args[$name]}
    done
  done
fi
echo "# load average at end: $(cut -d' ' -f1-3 /proc/loadavg)" >> "$results"

python3 - "$results" "$memory" <<'EOF'
import statistics, sys
rows = [l.split() for l in open(sys.argv[1]) if l.strip() and not l.startswith("#")]
memory = sys.argv[2] == "1"
def pick(group, case):
    return {int(r[2]): r for r in rows if r[0] == group and r[1] == case}
med = statistics.median
cases = [("uniform", "uniform"), ("transition", "uniform"), ("transition_damping", "uniform"),
         ("ga_uniform", "ga_uniform"), ("ga_transition_damping", "ga_uniform"), ("transition_spaced", "uniform")]
figures, per_rep = {}, {}
for case, _ in cases:
    longs, shorts = pick("step_long", case), pick("step_short", case)
    wall, cpu, solve, steps = [], [], [], 0
    for rep, l in longs.items():
        s = shorts.get(rep)
        if s is None:
            continue
        n = int(l[3]) - int(s[3])
        steps = int(l[3])
        wall.append((float(l[4]) - float(s[4])) / n * 1e3)
        cpu.append((float(l[6]) - float(s[6])) / n * 1e3)
        per_rep.setdefault(rep, {})[case] = (wall[-1], cpu[-1])
        solve.append(float(l[5]) / int(l[3]) * 1e3)
    if wall:
        figures[case] = (med(wall), med(cpu), med(solve), steps, med([float(l[4]) for l in longs.values()]))
cg = {}
for r in rows:
    if r[0] == "callgrind":
        cg.setdefault(r[1], []).append((int(r[3]), int(r[4]), float(r[5]) if len(r) > 5 else 0.0))
instructions, window = {}, {}
for case, runs in cg.items():
    if len(runs) == 2:
        (n1, i1, w1), (n0, i0, _) = sorted(runs, reverse=True)
        instructions[case] = (i1 - i0) / (n1 - n0)
        window[case] = w1
print("| per step, 1 km (median of %d reps) | steps | wall of the run, s | time loop wall per step, ms | time loop CPU per step, ms | solve_s / steps, ms | wall, CPU ratio (median of the reps' ratios) | instructions per step (callgrind) | instructions ratio |"
      % len(pick("step_long", "uniform")))
print("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
for case, base in cases:
    if case not in figures:
        continue
    f = figures[case]
    pairs = [v for v in per_rep.values() if case in v and base in v and min(v[base]) > 0]
    ratio = "–" if case == base or not pairs else "%.3f, %.3f" % (
        med([v[case][0] / v[base][0] for v in pairs]), med([v[case][1] / v[base][1] for v in pairs]))
    ir = instructions.get(case)
    ir_ratio = "–" if case == base or ir is None or base not in instructions else "%.3f" % (ir / instructions[base])
    print("| %s (vs %s) | %d | %.3f | %.4f | %.4f | %.4f | %s | %s | %s |" % (
        case, base, f[3], f[4], f[0], f[1], f[2], ratio, "–" if ir is None else "%.0f" % ir, ir_ratio))
print()
print("| instructions per step per DOF of the active window (callgrind run) | window mean DOFs | instructions per step per window DOF | ratio |")
print("|---|---:|---:|---:|")
for case, base in cases:
    if window.get(case) and window.get(base):
        per, per_base = instructions[case] / window[case], instructions[base] / window[base]
        print("| %s (vs %s) | %.1f | %.1f | %s |" % (case, base, window[case], per,
                                                  "–" if case == base else "%.3f" % (per / per_base)))
if memory:
    print()
    rss_of = lambda case: med([int(r[7]) for r in pick("memory", case).values()])
    print("| 100 km, 181 819 sleepers, 300 steps, frontal out of core 32 MiB | varied keys | peak RSS MiB (median) | above uniform MiB | bytes per sleeper per varied key |")
    print("|---|---:|---:|---:|---:|")
    for case, keys, uniform in (("uniform_100km", 0, "uniform_100km"), ("one_field", 1, "uniform_100km"),
                                ("two_fields", 2, "uniform_100km"), ("damping_field", 1, "uniform_100km"),
                                ("ga_uniform_100km", 0, "ga_uniform_100km"), ("ga_one_field", 1, "ga_uniform_100km"),
                                ("spacing", 1, "uniform_100km"), ("ga_spacing", 1, "ga_uniform_100km")):
        rss, base = rss_of(case), rss_of(uniform)
        per = "–" if keys == 0 else "%.1f" % ((rss - base) / 181819 / keys)
        print("| %s | %d | %.1f | %.1f | %s |" % (case, keys, rss / 2**20, (rss - base) / 2**20, per))
EOF
echo "raw numbers: $results" >&2
exit "$failed"
