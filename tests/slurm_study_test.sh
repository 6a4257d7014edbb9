#!/usr/bin/env bash
# tests/slurm_study_test.sh DATI_EXE SOURCE_DIR: a study run as a Slurm job array on a real
# single-node cluster (tests/slurm_cluster.sh) gives the same study.h5 as the same plan run locally.
#
#   1. the study (base: the embedded default input plus a random irregularity; a grid of two
#      speeds x two Monte Carlo samples of the irregularity's seed = 4 cases) is planned twice,
#      into A and B;
#   2. A runs locally (`dati study run A --jobs 2`), B's slurm.sbatch goes to `sbatch --wait`;
#   3. `dati study status B` reports every case completed; both are gathered and every dataset under
#      /cases, /grid and /statistics of the two study.h5 is equal bit for bit, except /cases/wall_s
#      (the cases' own run times), as are the datasets' attributes and the root attributes;
#   4. prints the Slurm path's per-task overhead: (P T - W) / N, W the sum of the cases' run.wall_s,
#      T the time from the submission to the end of `sbatch --wait` (and to the last case's end), N
#      the tasks, P = min(N, CPUs) the slots.
#
# Exit 77 (skipped) when slurm-wlm, munge or h5py is not installed, or when not run as root. On
# failure the daemons' logs and the array's output files are printed; the cluster is always stopped.
set -euo pipefail

if [ $# -ne 2 ]; then
  echo "usage: bash tests/slurm_study_test.sh DATI_EXE SOURCE_DIR" >&2
  exit 2
fi
dati="$(realpath "$1")"
source_dir="$(realpath "$2")"
# shellcheck source=tests/slurm_cluster.sh
source "$source_dir/tests/slurm_cluster.sh"

if why="$(slurm_cluster_missing)"; then
  echo "$why; skipped"
  exit 77
fi
if ! /usr/bin/python3 -c 'import h5py, numpy' 2>/dev/null; then
  echo "slurm_study_test: /usr/bin/python3 cannot import h5py and numpy (python3-h5py); skipped"
  exit 77
fi

fail() {
  echo "slurm_study_test: FAILED: $*" >&2
  exit 1
}

export OPENBLAS_NUM_THREADS=1
started=$(date +%s.%N)
slurm_cluster_start
echo "slurm_study_test: cluster up in $(slurm_cluster_since "$started") s:" \
  "node $SLURM_CLUSTER_NODE, $SLURM_CLUSTER_CPUS CPUs, $SLURM_CLUSTER_DIR"

work="$SLURM_CLUSTER_DIR/study"
mkdir "$work"
cd "$work"
SLURM_CLUSTER_EXTRA_LOGS="$work/B/slurm/*.out"

# The base: the embedded default input (examples/paper-ice2.ini) with a random irregularity over the
# whole track, whose seed the study draws per sample.
cp "$source_dir/examples/paper-ice2.ini" base.ini
printf '\n[irregularity.1]\ntype = random\n' >>base.ini
cat >study.ini <<'EOF'
[study]
base = base.ini
name = slurm-test
samples = 2
seed = 7

[grid]
vehicle.speed = 30, 50

[random]
irregularity.1.seed = seed
EOF
cases=4

"$dati" study plan study.ini -o A >plan_A.txt 2>&1 || fail "dati study plan A: $(cat plan_A.txt)"
"$dati" study plan study.ini -o B >plan_B.txt 2>&1 || fail "dati study plan B: $(cat plan_B.txt)"
[ -f B/slurm.sbatch ] || fail "dati study plan wrote no B/slurm.sbatch"

"$dati" study run A --jobs 2 >run_A.txt 2>&1 || fail "dati study run A --jobs 2: $(cat run_A.txt)"

# The array script runs "${DATI_EXE:-the dati that planned}"; the job inherits this environment
# (sbatch's default --export=ALL), SLURM_CONF included.
export DATI_EXE="$dati"
submitted=$(date +%s.%N)
# timeout: a stuck array fails here, with the logs, well before ctest's 300 s.
timeout 200 sbatch --wait B/slurm.sbatch >sbatch.txt 2>&1 ||
  fail "sbatch --wait B/slurm.sbatch: $(cat sbatch.txt)"
echo "slurm_study_test: $(cat sbatch.txt); sbatch --wait returned after" \
  "$(slurm_cluster_since "$submitted") s"
waited=$(date +%s.%N)

"$dati" study status B >status_B.txt 2>&1 || fail "dati study status B: $(cat status_B.txt)"
cat status_B.txt
# "study NAME: 4 cases: 4 done, 0 running, 0 failed, 0 pending"
if ! grep -Eq "(^|[^0-9])$cases done" status_B.txt ||
  grep -Eq "(^|[^0-9])[1-9][0-9]* (running|failed|pending)" status_B.txt; then
  fail "dati study status B does not say that all $cases cases are done"
fi

"$dati" study gather A >gather_A.txt 2>&1 || fail "dati study gather A: $(cat gather_A.txt)"
"$dati" study gather B >gather_B.txt 2>&1 || fail "dati study gather B: $(cat gather_B.txt)"

/usr/bin/python3 - A/study.h5 B/study.h5 "$cases" <<'EOF' || fail "A/study.h5 and B/study.h5 differ"
import sys
import h5py
import numpy as np

a_path, b_path, cases = sys.argv[1], sys.argv[2], int(sys.argv[3])
skip = {"/cases/wall_s"}
problems = []


def datasets(f):
    found = {}
    for group in ("cases", "grid", "statistics"):
        if group not in f:
            problems.append(f"{f.filename}: no /{group}")
            continue
        f[group].visititems(lambda name, obj: found.__setitem__(f"/{group}/{name}", obj)
                            if isinstance(obj, h5py.Dataset) else None)
    return found


def same_bits(x, y):
    if x.dtype.kind in "OSU" or y.dtype.kind in "OSU":
        return x.shape == y.shape and [str(v) for v in x.ravel()] == [str(v) for v in y.ravel()]
    return x.dtype == y.dtype and x.shape == y.shape and x.tobytes() == y.tobytes()


def attrs(obj):
    return {k: (v.decode() if isinstance(v, bytes) else v) for k, v in obj.attrs.items()}


with h5py.File(a_path, "r") as a, h5py.File(b_path, "r") as b:
    for k in ("format", "format_version", "cases", "grid_points", "samples", "seed"):
        if k not in a.attrs:
            problems.append(f"{a.filename}: no root attribute {k}")
    for k in sorted(set(a.attrs) | set(b.attrs)):
        if attrs(a).get(k) != attrs(b).get(k):
            problems.append(f"root attribute {k}: {attrs(a).get(k)!r} != {attrs(b).get(k)!r}")
    if int(a.attrs.get("cases", -1)) != cases:
        problems.append(f"root attribute cases = {a.attrs.get('cases')!r}, expected {cases}")
    da, db = datasets(a), datasets(b)
    if set(da) != set(db):
        problems.append(f"datasets only in A: {sorted(set(da) - set(db))}, "
                        f"only in B: {sorted(set(db) - set(da))}")
    compared = 0
    for name in sorted(set(da) & set(db)):
        if attrs(da[name]).keys() != attrs(db[name]).keys() or any(
                not np.array_equal(np.asarray(attrs(da[name])[k]), np.asarray(attrs(db[name])[k]))
                for k in attrs(da[name])):
            problems.append(f"{name}: attributes {attrs(da[name])} != {attrs(db[name])}")
        if name in skip:
            continue
        x, y = da[name][()], db[name][()]
        x = x.astype(str) if x.dtype.kind in "OS" else x
        y = y.astype(str) if y.dtype.kind in "OS" else y
        x, y = np.asarray(x), np.asarray(y)
        if not same_bits(x, y):
            where = ""
            if x.shape == y.shape and x.dtype.kind == "f" and y.dtype.kind == "f":
                xs, ys = x.ravel(), y.ravel()
                i = next(i for i in range(xs.size) if xs[i:i + 1].tobytes() != ys[i:i + 1].tobytes())
                where = f" (first at [{i}]: {float(xs[i]).hex()} != {float(ys[i]).hex()})"
            problems.append(f"{name}: A {x.dtype}{x.shape} {x!r} != B {y.dtype}{y.shape} {y!r}{where}")
        compared += 1
    for f in (a, b):
        status = [s.decode() if isinstance(s, bytes) else str(s) for s in f["/cases/status"][()]]
        if status != ["completed"] * cases:
            problems.append(f"{f.filename}: /cases/status = {status}")
        if "/cases/max" not in f or len(f["/cases/max"]) == 0:
            problems.append(f"{f.filename}: no maxima under /cases/max")
        if "/cases/parameters/irregularity.1.seed" not in f:
            problems.append(f"{f.filename}: no /cases/parameters/irregularity.1.seed")
    seed_key = "/cases/parameters/irregularity.1.seed"
    seeds = a[seed_key][()] if seed_key in a else []
    if len(set(np.asarray(seeds).tolist())) < 2:
        problems.append(f"the samples' seeds do not vary: {seeds}")
for p in problems:
    print("slurm_study_test:", p, file=sys.stderr)
if problems:
    sys.exit(1)
print(f"slurm_study_test: {compared} datasets under /cases, /grid, /statistics equal bit for bit "
      f"(/cases/wall_s left out), {cases} cases completed in both")
EOF

# Per-task overhead of the Slurm path: N tasks on P = min(N, CPUs) slots took T from the submission
# to the end of sbatch --wait; the cases themselves ran W = sum(run.wall_s). What the slots spent
# beyond the cases, per task: (P T - W) / N. sbatch --wait polls slurmctld 2, 10, 42, 74, ... s
# after the submission, so T is also given up to the last summary.json written (its mtime), T_last.
/usr/bin/python3 - "$work/B" "$cases" "$SLURM_CLUSTER_CPUS" "$submitted" "$waited" <<'EOF'
import glob, json, os, sys
directory, tasks, cpus = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
submitted, waited = float(sys.argv[4]), float(sys.argv[5])
summaries = sorted(glob.glob(directory + "/cases/*/summary.json"))
walls = sum(json.load(open(p))["run"]["wall_s"] for p in summaries)
last = max(os.stat(p).st_mtime for p in summaries)
slots = min(tasks, cpus)
t, t_last = waited - submitted, last - submitted
print(f"slurm_study_test: per-task overhead (P T - W)/N = {(slots * t - walls) / tasks:.2f} s to the end "
      f"of sbatch --wait, {(slots * t_last - walls) / tasks:.2f} s to the last case's end "
      f"(N = {tasks} tasks, P = {slots} CPUs, T = {t:.2f} s, T_last = {t_last:.2f} s, "
      f"W = {walls:.2f} s over {len(summaries)} summaries)")
EOF
echo "slurm_study_test: passed"
