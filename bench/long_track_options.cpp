// The long-track benchmark's command line (bench/long_track_bench.hpp).
#include "bench/long_track_bench.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "io/config.hpp"

namespace dati::bench {

void print_help(std::ostream& out) {
  out << R"(long_track_bench: one case of the long-track benchmark, one JSON line on stdout.

  --length-km=L            track length, km (> 0): track.sleepers = round(1000 L / 0.55) + 1
  --irregularity=WORD      none | fra4 (a random profile, FRA class 4, default band 1.524-304.8 m,
                           from x = 0 to the track's end, --harmonics harmonics, fixed seed)
  --harmonics=N            harmonics of the fra4 profile (default 1000: it repeats every 1.53 km)
  --seed=N                 seed of the fra4 profile (default 20261212)
  --solver=WORD            frontal | band (default frontal)
  --memory-budget=BYTES    0 (default): in core; > 0: frontal out of core within this budget
                           (K, M, G suffixes as in the INI key solver.memory_budget)
  --scratch-dir=DIR        the out-of-core scratch directory (default /var/tmp; not tmpfs)
  --window-tolerance=T     solver.window_tolerance (default 1e-12; 0 = the full solve every step)
  --max-steps=N            0 (default): the whole passage; > 0: only the first N steps
  --probe-csv=FILE         write per step the four probes (d, v, a), the contact forces, the pad
                           and ballast forces of the probe sleeper (shortest round-trip decimals)
  --envelopes-csv=FILE     write the envelopes (max/min per rail node, sleeper, ballast mass)
  --set=SECTION.KEY=VALUE  any input key (repeatable), applied after the case's own keys, e.g.
                           --set=rail.damping_ratio_1=0.01 (time.duration is always the case's)
  --label=TEXT             a name for the case in the JSON line and the table
  --compare-probes=A,B     compare two probe CSVs (JSON line: max relative difference per column)
  --compare-envelopes=A,B  compare two envelope CSVs
  --table=FILE             print the markdown table of a JSONL file of case lines
  --help                   this text

The JSON line: label, status, length_km, sleepers, dofs, steps (run), passage_steps (the whole
passage), simulated_metres, passage_metres, wall_seconds (run_dynamic_analysis), setup_seconds,
loop_seconds, finish_seconds, seconds_per_step, seconds_per_metre (loop time per simulated metre),
passage_seconds (setup + seconds_per_step x passage_steps + finish: measured when steps =
passage_steps, an extrapolation otherwise; "passage_scaled" says which), loop_cpu_seconds and
cpu_seconds_per_step (CPU time of the process, all threads, over the time loop: on a shared machine
closer to the cost than the wall time), segment_seconds_per_step (the loop's wall time per step in
each tenth of the steps: is the cost flat along the passage?), factorize_seconds and solve_seconds
(DynamicTimings: factorize_seconds covers the static start's solve and the stepper's set-up too),
parse_seconds (io::parse_config: the keys and the checks that need no model object),
track_seconds, cpu_user/system_seconds, load_average_start/end, peak_rss_bytes (getrusage
ru_maxrss at the end), peak_rss_after_setup_bytes (at step 0), the solver statistics
(scratch_bytes_read, factor_records_read, lowest/highest_dof_solved, ...), every DynamicTimings field
under "timings", and the maxima ("max", as in the JSON summary of dati run).
)";
}

namespace {

/// "--key=value" or "--key value"; returns false for an unknown key.
bool take_value(const std::string& argument, int& i, int argc, char** argv, const char* key,
                std::string& value) {
  const std::string prefix = std::string("--") + key;
  if (argument == prefix) {
    if (i + 1 >= argc) throw std::invalid_argument(prefix + " needs a value");
    value = argv[++i];
    return true;
  }
  if (argument.rfind(prefix + "=", 0) == 0) {
    value = argument.substr(prefix.size() + 1);
    return true;
  }
  return false;
}

double parse_real(const std::string& key, const std::string& text) {
  double value = 0.0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size() || !std::isfinite(value)) {
    throw std::invalid_argument("--" + key + "=" + text + ": not a real number");
  }
  return value;
}

std::int64_t parse_integer(const std::string& key, const std::string& text) {
  std::int64_t value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size()) {
    throw std::invalid_argument("--" + key + "=" + text + ": not an integer");
  }
  return value;
}

}  // namespace

/// Parses argv; returns nullopt after --help.
std::optional<Options> parse_arguments(int argc, char** argv) {
  Options options;
  bool have_length = false;
  for (int i = 1; i < argc; ++i) {
    const std::string argument = argv[i];
    std::string value;
    if (argument == "--help" || argument == "-h") {
      print_help(std::cout);
      return std::nullopt;
    } else if (take_value(argument, i, argc, argv, "length-km", value)) {
      options.length_km = parse_real("length-km", value);
      if (!(options.length_km > 0.0)) throw std::invalid_argument("--length-km=" + value + ": must be > 0");
      have_length = true;
    } else if (take_value(argument, i, argc, argv, "irregularity", value)) {
      if (value != "none" && value != "fra4")
        throw std::invalid_argument("--irregularity=" + value + ": expected none | fra4");
      options.irregularity = value;
    } else if (take_value(argument, i, argc, argv, "solver", value)) {
      if (value != "frontal" && value != "band")
        throw std::invalid_argument("--solver=" + value + ": expected frontal | band");
      options.solver = value;
    } else if (take_value(argument, i, argc, argv, "memory-budget", value)) {
      options.memory_budget = value;  // checked by the INI key's parser
    } else if (take_value(argument, i, argc, argv, "scratch-dir", value)) {
      options.scratch_dir = value;
    } else if (take_value(argument, i, argc, argv, "window-tolerance", value)) {
      options.window_tolerance = parse_real("window-tolerance", value);
      if (options.window_tolerance < 0.0)
        throw std::invalid_argument("--window-tolerance=" + value + ": must be >= 0");
    } else if (take_value(argument, i, argc, argv, "max-steps", value)) {
      options.max_steps = parse_integer("max-steps", value);
      if (options.max_steps < 0) throw std::invalid_argument("--max-steps=" + value + ": must be >= 0");
    } else if (take_value(argument, i, argc, argv, "harmonics", value)) {
      const std::int64_t harmonics = parse_integer("harmonics", value);
      if (harmonics < 1 || harmonics > 1000000)
        throw std::invalid_argument("--harmonics=" + value + ": must be in 1 .. 1000000");
      options.harmonics = static_cast<int>(harmonics);
    } else if (take_value(argument, i, argc, argv, "seed", value)) {
      const std::int64_t seed = parse_integer("seed", value);
      if (seed < 0) throw std::invalid_argument("--seed=" + value + ": must be >= 0");
      options.seed = static_cast<std::uint64_t>(seed);
    } else if (take_value(argument, i, argc, argv, "probe-csv", value)) {
      options.probe_csv = value;
    } else if (take_value(argument, i, argc, argv, "envelopes-csv", value)) {
      options.envelopes_csv = value;
    } else if (take_value(argument, i, argc, argv, "set", value)) {
      const std::size_t equals = value.find('=');
      if (equals == std::string::npos || equals == 0)
        throw std::invalid_argument("--set=" + value + ": expected section.key=value");
      options.settings.push_back(value);
    } else if (take_value(argument, i, argc, argv, "label", value)) {
      options.label = value;
    } else if (take_value(argument, i, argc, argv, "compare-probes", value)) {
      options.compare_probes = value;
    } else if (take_value(argument, i, argc, argv, "compare-envelopes", value)) {
      options.compare_envelopes = value;
    } else if (take_value(argument, i, argc, argv, "table", value)) {
      options.table = value;
    } else {
      throw std::invalid_argument("unknown argument '" + argument + "' (see --help)");
    }
  }
  const bool other_mode =
      !options.compare_probes.empty() || !options.compare_envelopes.empty() || !options.table.empty();
  if (!have_length && !other_mode) throw std::invalid_argument("--length-km is required (see --help)");
  return options;
}

}  // namespace dati::bench
