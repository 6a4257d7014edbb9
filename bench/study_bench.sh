#!/usr/bin/env bash
# The study runner's and gatherer's costs (docs/performance.md, "Studies"), run on purpose:
#
#   bash bench/study_bench.sh [path/to/dati] [work-directory]
#
# 1. The local runner: 64 cases of the default input (each with its own pad stiffness, within
#    +-0.4 %, so that no two cases are the same run) on 2 processes. Prints the wall time, the sum of
#    the cases' own times (each summary's run.wall_s: dati run's clock, from the run's start to its
#    last write), the ratio wall / (sum / 2), and the per-case overhead (2 x wall - sum) / 64: what a
#    case costs beyond its own run (fork, the input's parse and plan, lock, publish, log, the runner's
#    bookkeeping); and the part of it spent inside the case's process (its log's "after X s" minus
#    its wall_s).
# 2. The gatherer: a study of 10 000 cases (planned; each case given a copy of a real summary), the
#    time of `dati study gather` and the size of study.h5 per case.
# Needs python3 (standard library) for the arithmetic. The work directory (default: a fresh one in
# /tmp) is removed at the end unless given.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
dati="$(realpath "${1:-$here/build/release/dati}")"
work="${2:-}"
if [ -z "$work" ]; then
  work="$(mktemp -d /tmp/dati-study-bench-XXXXXX)"
  trap 'rm -rf "$work"' EXIT
fi
mkdir -p "$work"
cd "$work"
export OPENBLAS_NUM_THREADS=1

cat > runner.ini <<'INI'
[study]
samples = 64
[random]
pad.stiffness = uniform(239e6, 241e6)
INI
rm -rf runner
"$dati" study plan runner.ini -o runner > /dev/null
sync  # no write-back of earlier files (a previous run's 10 000 cases) during the measurement
start=$(date +%s.%N)
"$dati" study run runner --jobs 2 2> /dev/null
end=$(date +%s.%N)

cat > gather.ini <<'INI'
[study]
samples = 10000
[random]
pad.stiffness = uniform(239e6, 241e6)
INI
rm -rf gather
plan_start=$(date +%s.%N)
"$dati" study plan gather.ini -o gather > /dev/null
plan_end=$(date +%s.%N)
for d in gather/cases/*/; do cp runner/cases/000000/summary.json "$d"; done
gather_start=$(date +%s.%N)
"$dati" study gather gather > /dev/null
gather_end=$(date +%s.%N)

python3 - "$start" "$end" "$plan_start" "$plan_end" "$gather_start" "$gather_end" <<'PY'
import glob, json, os, re, sys
start, end, plan_start, plan_end, gather_start, gather_end = map(float, sys.argv[1:])
own, inside = [], []
for case in sorted(glob.glob("runner/cases/*")):
    wall_s = json.load(open(case + "/summary.json"))["run"]["wall_s"]
    after = float(re.search(r"after ([0-9.]+) s", open(case + "/log.txt").read()).group(1))
    own.append(wall_s)
    inside.append(after - wall_s)
wall = end - start
n = len(own)
print("| measure | value |")
print("|---|---|")
print(f"| local runner: 64 cases on 2 processes, wall | {wall:.2f} s |")
print(f"| sum of the cases' own times | {sum(own):.2f} s (mean {sum(own) / n * 1000:.1f} ms) |")
print(f"| wall / (sum / 2) | {wall / (sum(own) / 2):.3f} (target <= 1.1) |")
print(f"| per-case overhead (2 wall - sum) / 64 | {(2 * wall - sum(own)) / n * 1000:.1f} ms (target <= 20 ms) |")
print(f"| of which inside the case's process | {sum(inside) / n * 1000:.1f} ms |")
print(f"| plan of 10 000 cases | {plan_end - plan_start:.2f} s |")
print(f"| gather of 10 000 cases | {gather_end - gather_start:.2f} s (target <= 5 s) |")
size = os.path.getsize("gather/study.h5")
print(f"| study.h5 of 10 000 cases | {size / 1e6:.2f} MB, {size / 10000:.0f} B per case (target <= 1 KiB) |")
PY
