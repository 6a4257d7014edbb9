# Sourced by the bench/run_*_bench.sh scripts (needs $source_dir and $build_dir, empty for the default).
# build_bench TARGET [NICENESS]: configures the `bench` CMake preset (into $build_dir when set, else
# build/bench, which it then names in $build_dir) and builds TARGET there, at the given niceness.
build_bench() {
  local target=$1 niceness=${2:-0}
  local configure=(cmake --preset bench)
  if [[ -n "$build_dir" ]]; then
    build_dir=$(realpath -m "$build_dir")  # the preset is configured from the source directory
    configure+=(-B "$build_dir")
  else
    build_dir=$source_dir/build/bench
  fi
  (cd "$source_dir" && "${configure[@]}" >&2)
  nice -n "$niceness" cmake --build "$build_dir" --target "$target" -j2 >&2
}
