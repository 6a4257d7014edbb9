#!/usr/bin/env bash
# The linear-solver benchmark, end to end: configure and build solver_bench with the
# `bench` CMake preset, describe the machine, run every configuration, print markdown on stdout
# (progress on stderr). docs/performance.md was made with it.
#
# usage: bench/run_solver_bench.sh [--quick] [--build-dir=DIR] [--scratch-dir=DIR] [--repeats=N]
#                                  [--no-disk-test] [--priority=N] [-- more solver_bench options]
#   --quick          skip n = 1e7 (which needs ~4 GiB for CHOLMOD and a few minutes)
#   --build-dir      default: the preset's binaryDir (build/bench)
#   --scratch-dir    where the out-of-core factor and the reference solution go (default /tmp;
#                    must be a real disk, not tmpfs: the scratch store refuses tmpfs)
#   --no-disk-test   skip the 256 MiB O_DIRECT dd throughput test of the scratch disk
#   --priority=N     run solver_bench in a new session whose scheduler autogroup has nice N (e.g.
#                    -10; negative needs root/CAP_SYS_NICE). On a machine shared with other work,
#                    the kernel's autogroups share the CPU per session whatever a process's own nice
#                    value is; this gives the benchmark its own, weightier group so that its wall
#                    times approach its CPU times. Only the benchmark's processes are affected.
# Exit status: that of solver_bench (0 all ran and agree with LAPACK, 2 a check failed, 1 error).
set -euo pipefail

source_dir=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build_dir=""
scratch_dir=/tmp
sizes=1e4,1e5,1e6,1e7
repeats=3
disk_test=1
priority=""
extra=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --quick) sizes=1e4,1e5,1e6 ;;
    --build-dir=*) build_dir=${1#*=} ;;
    --scratch-dir=*) scratch_dir=${1#*=} ;;
    --repeats=*) repeats=${1#*=} ;;
    --no-disk-test) disk_test=0 ;;
    --priority=*) priority=${1#*=} ;;
    --) shift; extra=("$@"); break ;;
    *) echo "run_solver_bench.sh: unknown argument '$1' (see the header of this script)" >&2; exit 1 ;;
  esac
  shift
done

source "$source_dir/bench/build_bench.sh"
build_bench solver_bench

mkdir -p "$scratch_dir"
cpu=$(lscpu | sed -n 's/^Model name: *//p' | head -1)
cores=$(nproc)
memory=$(awk '/MemTotal/ {printf "%.1f GiB", $2 / 1048576}' /proc/meminfo)
filesystem=$(df -T "$scratch_dir" | awk 'NR == 2 {print $1 " (" $2 ")"}')
device=$(df "$scratch_dir" | awk 'NR == 2 {print $1}' | sed 's|/dev/||; s|[0-9]*$||')
rotational=$(cat "/sys/block/$device/queue/rotational" 2>/dev/null || echo "?")
commit=$(git -C "$source_dir" rev-parse --short=12 HEAD 2>/dev/null || echo unknown)
changed=$(git -C "$source_dir" status --porcelain 2>/dev/null | wc -l)

echo "## Machine and command"
echo
echo "- CPU: $cpu, $cores cores ($(lscpu | sed -n 's/^Thread(s) per core: *//p') thread per core; L2 $(lscpu | sed -n 's/^L2 cache: *//p'), L3 $(lscpu | sed -n 's/^L3 cache: *//p'))"
echo "- Memory: $memory; kernel $(uname -r)"
echo "- Scratch: \`$scratch_dir\` on $filesystem, rotational=$rotational"
if [[ $disk_test == 1 ]]; then
  probe="$scratch_dir/dati-bench-disk-probe-$$"
  write=$(dd if=/dev/zero of="$probe" bs=1M count=256 oflag=direct conv=fsync 2>&1 | awk -F', ' '/copied/ {print $NF}')
  read=$(dd if="$probe" of=/dev/null bs=1M iflag=direct 2>&1 | awk -F', ' '/copied/ {print $NF}')
  rm -f "$probe"
  echo "- Scratch disk, sequential O_DIRECT 1 MiB blocks (dd, 256 MiB): write $write, read $read"
fi
echo "- Source: commit $commit, $changed uncommitted paths; compiler $(c++ --version | head -1)"
echo "- LAPACK: $(readlink -f /usr/lib/x86_64-linux-gnu/liblapack.so.3)"
echo "- Command: \`bench/run_solver_bench.sh $([[ $sizes == 1e4,1e5,1e6 ]] && echo '--quick ')--scratch-dir=$scratch_dir --repeats=$repeats${priority:+ --priority=$priority}\` on $(date -u '+%Y-%m-%d %H:%M UTC'), i.e."
echo "  \`solver_bench --sizes=$sizes --repeats=$repeats --scratch-dir=$scratch_dir ${extra[*]:-}\`${priority:+, in its own scheduler autogroup at nice $priority}"
echo "- Load average before the run: $(cut -d' ' -f1-3 /proc/loadavg)"
echo

run=("$build_dir/bench/solver_bench" --sizes="$sizes" --repeats="$repeats" --scratch-dir="$scratch_dir" "${extra[@]}")
set +e
if [[ -n "$priority" ]]; then
  setsid --wait bash -c 'echo "$0" > /proc/self/autogroup && exec "$@"' "$priority" "${run[@]}"
else
  "${run[@]}"
fi
status=$?
set -e
exit $status
