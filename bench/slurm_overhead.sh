#!/usr/bin/env bash
# bench/slurm_overhead.sh [DATI_EXE]: what a Slurm job-array task costs beyond its work, on a
# single-node cluster started for the purpose (tests/slurm_cluster.sh; root, slurm-wlm and munge).
# Run on purpose (not part of ctest); takes about a minute on 2 cores.
#
# Arrays of N tasks (N = SLURM_OVERHEAD_TASKS, default 16) on P = min(N, CPUs) slots:
#   true      `sbatch --array=0-(N-1) --wrap true`: Slurm alone;
#   study     a study of N cases (the embedded default input, a grid of N speeds), its slurm.sbatch;
#   local     the same plan run by `dati study run DIR --jobs P`, for comparison.
# T is the time from the submission to the end of the wait, W the sum of the cases' own run times
# (summary.json run.wall_s; 0 for `true`). The per-task overhead is what the slots spent beyond the
# work, per task: (P T - W) / N. Slurm arrays are waited for twice: by `sbatch --wait`, which polls
# slurmctld 2, 10, 42, 74, ... s after the submission (sleeps of 2, 8, then 32 s), and by polling
# squeue every 0.1 s; for the study, T_last is the time to the last case's end (the newest
# summary.json), which leaves out the wait's own latency.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
dati="$(realpath "${1:-$here/build/release/dati}")"
tasks="${SLURM_OVERHEAD_TASKS:-16}"
# shellcheck source=tests/slurm_cluster.sh
source "$here/tests/slurm_cluster.sh"
if why="$(slurm_cluster_missing)"; then
  echo "$why" >&2
  exit 2
fi
have_study=1
"$dati" study --help >/dev/null 2>&1 || have_study=0

export OPENBLAS_NUM_THREADS=1
slurm_cluster_start
slots=$((tasks < SLURM_CLUSTER_CPUS ? tasks : SLURM_CLUSTER_CPUS))
work="$SLURM_CLUSTER_DIR/bench"
mkdir "$work"
cd "$work"

now() { date +%s.%N; }

# wait_gone JOB: polls squeue every 0.1 s until the job (every task of the array) has left it.
wait_gone() {
  while [ -n "$(squeue --noheader --jobs="$1" --format=%i 2>/dev/null)" ]; do
    sleep 0.1
  done
}

# sum_walls DIR: the sum of run.wall_s over DIR/cases/*/summary.json.
sum_walls() {
  /usr/bin/python3 -c '
import glob, json, sys
paths = glob.glob(sys.argv[1] + "/cases/*/summary.json")
print(sum(json.load(open(p))["run"]["wall_s"] for p in paths))' "$1"
}

# last_end DIR T0: seconds from T0 to the newest DIR/cases/*/summary.json (the last case's end).
last_end() {
  /usr/bin/python3 -c '
import glob, os, sys
paths = glob.glob(sys.argv[1] + "/cases/*/summary.json")
print(max(os.stat(p).st_mtime for p in paths) - float(sys.argv[2]))' "$1" "$2"
}

# per_task T W: (P T - W) / N.
per_task() {
  awk -v p="$slots" -v t="$1" -v w="$2" -v n="$tasks" 'BEGIN { printf "%.4f", (p * t - w) / n }'
}

# report WHAT T W [T_LAST]
report() {
  local line
  line=$(printf '%-34s T = %6.2f s  W = %6.2f s  (P T - W)/N = %5.2f s' "$1" "$2" "$3" \
    "$(per_task "$2" "$3")")
  if [ $# -ge 4 ]; then
    line+=$(printf '   T_last = %6.2f s  (P T_last - W)/N = %5.2f s' "$4" "$(per_task "$4" "$3")")
  fi
  echo "$line"
}

echo "slurm_overhead: $tasks tasks on $slots of $SLURM_CLUSTER_CPUS CPUs (node $SLURM_CLUSTER_NODE)"

t0=$(now)
sbatch --wait --array=0-$((tasks - 1)) --output=/dev/null --wrap true >/dev/null
report "true, sbatch --wait" "$(slurm_cluster_since "$t0")" 0
t0=$(now)
job=$(sbatch --parsable --array=0-$((tasks - 1)) --output=/dev/null --wrap true)
wait_gone "$job"
report "true, squeue polled" "$(slurm_cluster_since "$t0")" 0

if [ "$have_study" -eq 0 ]; then
  echo "slurm_overhead: $dati has no study command; the study arrays are left out"
  exit 0
fi

cat >study.ini <<EOF
[study]
name = overhead
[grid]
vehicle.speed = $(seq -s ', ' 20 2 $((20 + 2 * (tasks - 1))))
EOF
for d in wait poll local; do
  "$dati" study plan study.ini -o "$d" >/dev/null
done
export DATI_EXE="$dati"

t0=$(now)
sbatch --wait wait/slurm.sbatch >/dev/null
report "study, sbatch --wait" "$(slurm_cluster_since "$t0")" "$(sum_walls wait)" \
  "$(last_end wait "$t0")"
t0=$(now)
job=$(sbatch --parsable poll/slurm.sbatch)
wait_gone "${job%%;*}"
report "study, squeue polled" "$(slurm_cluster_since "$t0")" "$(sum_walls poll)" \
  "$(last_end poll "$t0")"
t0=$(now)
"$dati" study run local --jobs "$slots" >/dev/null 2>&1
report "study, dati study run --jobs $slots" "$(slurm_cluster_since "$t0")" "$(sum_walls local)" \
  "$(last_end local "$t0")"
