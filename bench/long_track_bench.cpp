// long_track_bench: the long-track benchmark (docs/performance.md, "Long tracks").
//
// One case per process (so that its peak RSS is its own):
//   long_track_bench --length-km=L [--irregularity=none|fra4] [--solver=frontal|band]
//                    [--memory-budget=BYTES] [--scratch-dir=DIR] [--window-tolerance=T]
//                    [--max-steps=N] [--harmonics=N] [--probe-csv=FILE] [--envelopes-csv=FILE]
//                    [--label=TEXT]
// runs solver::run_dynamic_analysis on the embedded default input (examples/paper-ice2.ini: one ICE2
// half car at 44.444 m/s, dt = 1e-4 s, static start) with track.sleepers = round(L / 0.55 m) + 1 and
// the whole passage (the train from its auto start, last wheel two spacings into the track, until
// its leading wheel is two spacings before the track's end), or its first N steps, and prints ONE
// JSON line on stdout (fields: print_help() below). Exit status 0 completed, 2 numerical failure
// (the JSON line then has "status": "failed" and "error"), 1 bad arguments or another error.
//
// Two more modes, used by bench/run_long_track_bench.sh:
//   long_track_bench --compare-probes=A.csv,B.csv     probe / contact-force histories of two runs
//   long_track_bench --compare-envelopes=A.csv,B.csv  envelopes of two runs
// print one JSON line: per column (quantity), max |a - b| over the rows divided by the column's peak
// magnitude max(|a|, |b|), and the worst of them ("max_relative_difference").
//   long_track_bench --table=FILE.jsonl               the markdown table of a results file.

#include <exception>
#include <iostream>
#include <optional>

#include "bench/long_track_bench.hpp"

int main(int argc, char** argv) {
  using namespace dati::bench;
  try {
    const std::optional<Options> options = parse_arguments(argc, argv);
    if (!options) return 0;
    if (!options->compare_probes.empty())
      return compare_csv(options->compare_probes, "probes", 1, options->label);
    if (!options->compare_envelopes.empty())
      return compare_csv(options->compare_envelopes, "envelopes", 2, options->label);
    if (!options->table.empty()) return print_table(options->table);
    return run_case(*options);
  } catch (const std::exception& e) {
    std::cerr << "long_track_bench: " << e.what() << "\n";
    return 1;
  }
}
