#pragma once
// The long-track benchmark's parts (bench/long_track_bench.cpp: the command line and main): the
// options, one case (bench/long_track_case.cpp), the comparisons of two runs' CSV files and the
// markdown table of a results file (bench/long_track_compare.cpp).

#include <chrono>
#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace dati::bench {

using Clock = std::chrono::steady_clock;

constexpr double kSleeperSpacing = 0.55;  ///< m, of the embedded default input (checked at run time)

struct Options {
  double length_km = 0.0;
  std::string irregularity = "none";  ///< none | fra4
  std::string solver = "frontal";     ///< frontal | band
  std::string memory_budget = "0";    ///< bytes, optional K/M/G suffix (the INI key's syntax)
  std::string scratch_dir = "/var/tmp";
  double window_tolerance = 1e-12;
  std::int64_t max_steps = 0;  ///< 0 = whole passage
  int harmonics = 1000;        ///< of the fra4 profile
  std::uint64_t seed = 20261212;
  std::string probe_csv, envelopes_csv, label;
  std::vector<std::string> settings;  ///< --set=section.key=value, applied after the case's keys
  // Other modes.
  std::string compare_probes, compare_envelopes, table;
};

void print_help(std::ostream& out);
/// Parses argv; returns nullopt after --help. Throws std::invalid_argument for a bad argument.
std::optional<Options> parse_arguments(int argc, char** argv);

/// Runs one case and prints its JSON line; 0 completed, 2 numerical failure.
int run_case(const Options& options);

/// Compares the CSV files of `pair` ("A.csv,B.csv", `kind` probes or envelopes, the first
/// `key_columns` columns identify a row) and prints one JSON line; 0 on success.
int compare_csv(const std::string& pair, const char* kind, std::size_t key_columns, const std::string& label);
/// Prints the markdown table of a results file (JSON lines); 0 on success.
int print_table(const std::string& path);

}  // namespace dati::bench
