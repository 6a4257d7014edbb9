#!/usr/bin/env bash
# The machine's floor for a time step's cost: builds machine_floor with the `bench` CMake preset
# (only that target) and runs it on one core, pinned to CPU 0 with taskset when it exists, at nice 0.
# Prints the markdown table (read and read+write bandwidth from 32 KiB to 512 MiB, multiply-add
# latency and scalar/SSE2/gather throughput, best and median of --repeats) on stdout, or one JSON
# object with --json; build output goes to stderr. Needs ~520 MiB of memory and about 10 s.
# Run it on an otherwise idle machine: another process on the same core halves the figures.
#
# usage: bench/machine_floor.sh [--build-dir=DIR] [--cpu=N] [machine_floor options: --json, --repeats=N]
#   --build-dir  default: the preset's binaryDir (build/bench)
#   --cpu        the CPU to pin to (default 0)
set -euo pipefail

source_dir=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build_dir=""
cpu=0
extra=()
for arg in "$@"; do
  case "$arg" in
    --build-dir=*) build_dir=${arg#--build-dir=} ;;
    --cpu=*) cpu=${arg#--cpu=} ;;
    *) extra+=("$arg") ;;
  esac
done

source "$source_dir/bench/build_bench.sh"
build_bench machine_floor 0

pin=()
if command -v taskset >/dev/null 2>&1; then
  pin=(taskset -c "$cpu")
else
  echo "machine_floor.sh: taskset not found, running unpinned" >&2
fi
exec nice -n 0 "${pin[@]}" "$build_dir/bench/machine_floor" "${extra[@]}"
