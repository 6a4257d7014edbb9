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

#include <sys/resource.h>
#include <time.h>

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

#include <nlohmann/json.hpp>

#include "io/config.hpp"
#include "io/default_input.hpp"
#include "model/track.hpp"
#include "model/train.hpp"
#include "solver/analysis.hpp"
#include "solver/dynamic_analysis.hpp"
#include "solver/linear_solver.hpp"
#include "solver/results.hpp"

namespace dati::bench {
namespace {

using Clock = std::chrono::steady_clock;
using json = nlohmann::ordered_json;

double seconds_between(Clock::time_point from, Clock::time_point to) {
  return std::chrono::duration<double>(to - from).count();
}

/// Peak resident set of this process so far, bytes (getrusage ru_maxrss, KiB on Linux). Page cache
/// (the scratch file's pages included) is not counted.
std::uint64_t peak_rss_bytes() {
  rusage usage{};
  if (getrusage(RUSAGE_SELF, &usage) != 0) return 0;
  return static_cast<std::uint64_t>(usage.ru_maxrss) * 1024u;
}

/// User and system CPU time of this process so far, s.
std::pair<double, double> cpu_seconds() {
  rusage usage{};
  if (getrusage(RUSAGE_SELF, &usage) != 0) return {0.0, 0.0};
  const auto seconds = [](const timeval& t) {
    return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec);
  };
  return {seconds(usage.ru_utime), seconds(usage.ru_stime)};
}

/// CPU time of this process (all threads, user + system) so far, s.
double process_cpu_seconds() {
  timespec t{};
  if (clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t) != 0) return 0.0;
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

/// The 1-minute load average (/proc/loadavg), -1 if unreadable: how busy the shared machine was.
double load_average() {
  std::ifstream in("/proc/loadavg");
  double load = -1.0;
  if (!(in >> load)) return -1.0;
  return load;
}

// ---------------------------------------------------------------------------------------------
// Arguments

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
parse_seconds (io::parse_config, which builds a Track and the irregularities to check them),
track_seconds, cpu_user/system_seconds, load_average_start/end, peak_rss_bytes (getrusage
ru_maxrss at the end), peak_rss_after_setup_bytes (at step 0), the solver statistics
(scratch_bytes_read, factor_records_read, lowest/highest_dof_solved, ...), every DynamicTimings field
under "timings", and the maxima ("max", as in the JSON summary of dati run).
)";
}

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

// ---------------------------------------------------------------------------------------------
// CSV output

/// A buffered output file; every write error is an exception naming the path.
class CsvFile {
 public:
  explicit CsvFile(const std::string& path) : path_(path), file_(std::fopen(path.c_str(), "w")) {
    if (file_ == nullptr) throw std::system_error(errno, std::generic_category(), "cannot create " + path);
    buffer_.resize(1 << 20);
    std::setvbuf(file_.get(), buffer_.data(), _IOFBF, buffer_.size());
  }
  CsvFile(const CsvFile&) = delete;
  CsvFile& operator=(const CsvFile&) = delete;
  ~CsvFile() = default;  // an unclosed file (on an exception) is closed without a check

  void text(const std::string& s) { write(s.data(), s.size()); }
  /// One number in the shortest decimal form that reads back to the same double, then `separator`.
  void number(double value, char separator) {
    char digits[40];
    const auto [end, error] = std::to_chars(digits, digits + sizeof(digits) - 1, value);
    if (error != std::errc()) throw std::runtime_error("cannot format a number for " + path_);
    *end = separator;
    write(digits, static_cast<std::size_t>(end + 1 - digits));
  }
  void integer(std::int64_t value, char separator) {
    char digits[24];
    const auto [end, error] = std::to_chars(digits, digits + sizeof(digits) - 1, value);
    if (error != std::errc()) throw std::runtime_error("cannot format a number for " + path_);
    *end = separator;
    write(digits, static_cast<std::size_t>(end + 1 - digits));
  }
  void close() {
    std::FILE* file = file_.release();
    if (std::fclose(file) != 0)
      throw std::system_error(errno, std::generic_category(), "cannot write " + path_);
  }

 private:
  void write(const char* data, std::size_t size) {
    if (std::fwrite(data, 1, size, file_.get()) != size)
      throw std::system_error(errno, std::generic_category(), "cannot write " + path_);
  }
  struct Closer {
    void operator()(std::FILE* file) const { std::fclose(file); }
  };
  std::string path_;
  std::vector<char> buffer_;  // the stdio buffer; declared before file_, so destroyed after it is closed
  std::unique_ptr<std::FILE, Closer> file_;
};

// ---------------------------------------------------------------------------------------------
// The sink

/// Stores nothing per step (the run keeps the maxima); optionally streams the probe histories and
/// writes the envelopes. Records when the run reached begin, step 0, the last step and end, and the
/// peak RSS after the set-up.
class BenchSink final : public solver::ResultSink {
 public:
  BenchSink(const std::string& probe_csv, const std::string& envelopes_csv) : envelopes_path_(envelopes_csv) {
    if (!probe_csv.empty()) probes_.emplace(probe_csv);
  }
  void begin(const solver::RunLayout& layout) override {
    begin_time_ = Clock::now();
    layout_steps_ = layout.steps;
    wheels_ = layout.wheels;
    if (probes_) {
      probes_->text("step,time_s");
      for (const char* name : solver::kProbeNames) {
        probes_->text(std::string(",") + name + "_displacement_m," + name + "_velocity_m_s," + name +
                      "_acceleration_m_s2");
      }
      for (int j = 0; j < wheels_; ++j) probes_->text(",contact_force_" + std::to_string(j) + "_N");
      probes_->text(",pad_force_N,ballast_force_N\n");
    }
  }
  void static_field(const solver::TrackField& /*field*/) override {}
  void step(const solver::StepRecord& record) override {
    if (record.step == 0) {
      first_step_time_ = Clock::now();
      first_step_cpu_ = process_cpu_seconds();
      rss_after_setup_ = peak_rss_bytes();
    }
    last_step_ = record.step;
    if (record.step > 0 && layout_steps_ > 0) {
      // The loop's wall time in kSegments equal parts of the planned steps (is a step's cost flat
      // along the passage?).
      const auto segment = static_cast<std::size_t>((record.step - 1) * kSegments / layout_steps_);
      if (segment < kSegments) {
        const Clock::time_point now = Clock::now();
        segment_seconds_[segment] += seconds_between(previous_step_time_, now);
        ++segment_steps_[segment];
        previous_step_time_ = now;
      }
    } else {
      previous_step_time_ = Clock::now();
    }
    if (probes_) {
      CsvFile& out = *probes_;
      out.integer(record.step, ',');
      out.number(record.time, ',');
      for (const solver::ProbeValue& p : record.probe) {
        out.number(p.displacement, ',');
        out.number(p.velocity, ',');
        out.number(p.acceleration, ',');
      }
      for (double f : record.contact_force) out.number(f, ',');
      out.number(record.pad_force, ',');
      out.number(record.ballast_force, '\n');
    }
    last_step_time_ = Clock::now();
    if (record.step == layout_steps_) last_step_cpu_ = process_cpu_seconds();
  }
  void envelopes(const solver::Envelopes& envelopes) override {
    if (envelopes_path_.empty()) return;
    CsvFile out(envelopes_path_);
    out.text("field,index,max_m,min_m\n");
    const auto rows = [&out](const char* field, const std::vector<double>& max,
                             const std::vector<double>& min) {
      for (std::size_t k = 0; k < max.size(); ++k) {
        out.text(field);
        out.integer(static_cast<std::int64_t>(k), ',');
        out.number(max[k], ',');
        out.number(min[k], '\n');
      }
    };
    rows("rail,", envelopes.max.rail, envelopes.min.rail);
    rows("sleeper,", envelopes.max.sleeper, envelopes.min.sleeper);
    rows("ballast,", envelopes.max.ballast, envelopes.min.ballast);
    out.close();
  }
  void end(const solver::RunSummary& /*summary*/) override {
    end_time_ = Clock::now();
    if (probes_) probes_->close();
    probes_.reset();
  }

  Clock::time_point begin_time() const { return begin_time_; }
  Clock::time_point first_step_time() const { return first_step_time_; }
  Clock::time_point last_step_time() const { return last_step_time_; }
  Clock::time_point end_time() const { return end_time_; }
  std::uint64_t rss_after_setup() const { return rss_after_setup_; }
  /// CPU time of the process (all threads) from step 0 to the last planned step, s (0 if the run
  /// did not reach it).
  double loop_cpu_seconds() const { return last_step_cpu_ > 0.0 ? last_step_cpu_ - first_step_cpu_ : 0.0; }
  std::int64_t last_step() const { return last_step_; }
  static constexpr std::size_t kSegments = 10;
  /// Mean wall time per step (s) in each tenth of the planned steps (0 for a tenth not reached).
  std::vector<double> segment_seconds_per_step() const {
    std::vector<double> per_step(kSegments, 0.0);
    for (std::size_t k = 0; k < kSegments; ++k) {
      if (segment_steps_[k] > 0) per_step[k] = segment_seconds_[k] / static_cast<double>(segment_steps_[k]);
    }
    return per_step;
  }

 private:
  std::optional<CsvFile> probes_;
  std::string envelopes_path_;
  std::int64_t layout_steps_ = 0, last_step_ = -1;
  int wheels_ = 0;
  Clock::time_point begin_time_{}, first_step_time_{}, last_step_time_{}, end_time_{}, previous_step_time_{};
  std::array<double, kSegments> segment_seconds_{};
  std::array<std::int64_t, kSegments> segment_steps_{};
  std::uint64_t rss_after_setup_ = 0;
  double first_step_cpu_ = 0.0, last_step_cpu_ = 0.0;
};

// ---------------------------------------------------------------------------------------------
// One case

struct CaseConfig {
  model::Config config;
  std::int64_t sleepers = 0;
  std::int64_t passage_steps = 0;
  double parse_seconds = 0.0;
};

/// The embedded default input with the case's keys, then the time.duration of the whole passage
/// (or of max_steps steps).
CaseConfig make_case_config(const Options& options) {
  CaseConfig made;
  made.sleepers = std::llround(options.length_km * 1000.0 / kSleeperSpacing) + 1;
  const std::string origin = "long_track_bench";
  std::vector<io::Assignment> keys = {
      {"track.sleepers", std::to_string(made.sleepers), origin},
      {"solver.type", options.solver, origin},
      {"solver.memory_budget", options.memory_budget, origin},
      {"solver.window_tolerance", io::format_real(options.window_tolerance), origin},
      {"output.snapshot_interval", "0", origin},
  };
  if (options.irregularity == "fra4") {
    keys.push_back({"irregularity.1.type", "random", origin});
    keys.push_back({"irregularity.1.spectrum", "fra-4", origin});
    keys.push_back({"irregularity.1.start", "0", origin});
    keys.push_back({"irregularity.1.harmonics", std::to_string(options.harmonics), origin});
    keys.push_back({"irregularity.1.seed", std::to_string(options.seed), origin});
  }
  for (const std::string& setting : options.settings) {
    const std::size_t equals = setting.find('=');
    keys.push_back({setting.substr(0, equals), setting.substr(equals + 1), "--set"});
  }
  const Clock::time_point start = Clock::now();
  made.config = io::parse_config({io::kDefaultInputName, std::string(io::kDefaultInputText)}, keys);
  made.parse_seconds = seconds_between(start, Clock::now());
  model::Config& config = made.config;
  made.sleepers = config.track.sleepers;  // a --set=track.sleepers wins
  if (config.track.sleeper_spacing != kSleeperSpacing) {
    throw std::runtime_error("the embedded input's track.sleeper_spacing is " +
                             io::format_real(config.track.sleeper_spacing) + " m, this benchmark assumes " +
                             io::format_real(kSleeperSpacing) + " m");
  }
  if (config.solver.type == model::SolverType::Frontal && config.solver.memory_budget > 0) {
    config.solver.scratch_dir = options.scratch_dir;
  }
  // The whole passage: from the auto start (last wheel two spacings into the track) until the
  // leading wheel is two spacings before the track's end.
  const std::vector<model::Wheel> wheels = model::train_wheels(config.vehicle);
  const model::TrainMotion motion = model::train_motion(config, wheels);
  const double track_length = static_cast<double>(made.sleepers - 1) * config.track.sleeper_spacing;
  const double leading_end = track_length - 2.0 * config.track.sleeper_spacing;
  const double dt = config.time.step;
  made.passage_steps =
      static_cast<std::int64_t>(std::floor((leading_end - motion.leading_start) / motion.speed / dt));
  if (made.passage_steps < 1)
    throw std::invalid_argument("--length-km: the track is too short for the train");
  const std::int64_t steps =
      options.max_steps > 0 ? std::min(options.max_steps, made.passage_steps) : made.passage_steps;
  // The run takes floor(duration / dt + 1e-9) steps: exactly `steps`.
  config.time.duration = static_cast<double>(steps) * dt;
  model::train_motion(config, wheels);  // throws if the train would leave the track
  return made;
}

json statistics_json(const solver::SolverStatistics& s) {
  return {{"name", s.name},
          {"dofs", s.dofs},
          {"max_front", s.max_front},
          {"predicted_factor_bytes", s.predicted_factor_bytes},
          {"factor_bytes", s.factor_bytes},
          {"scratch_bytes_written", s.scratch_bytes_written},
          {"scratch_bytes_read", s.scratch_bytes_read},
          {"analyze_seconds", s.analyze_seconds},
          {"factorize_seconds", s.factorize_seconds},
          {"solve_seconds", s.solve_seconds},
          {"solves", s.solves},
          {"window_solves", s.window_solves},
          {"lowest_dof_solved", s.lowest_dof_solved},
          {"highest_dof_solved", s.highest_dof_solved},
          {"factor_records_read", s.factor_records_read}};
}

/// Every field of DynamicTimings (a field added to the struct is added here too).
json timings_json(const solver::DynamicTimings& t) {
  return {{"setup_seconds", t.setup_seconds},
          {"factorize_seconds", t.factorize_seconds},
          {"rhs_seconds", t.rhs_seconds},
          {"solve_seconds", t.solve_seconds},
          {"contact_seconds", t.contact_seconds},
          {"update_seconds", t.update_seconds},
          {"output_seconds", t.output_seconds},
          {"steps", t.steps},
          {"contact_iterations", t.contact_iterations},
          {"max_contact_iterations", t.max_contact_iterations},
          {"max_contact_residual", t.max_contact_residual},
          {"wheel_steps_without_contact", t.wheel_steps_without_contact},
          {"response_fills", t.response_fills},
          {"largest_window", t.largest_window},
          {"window_reach", t.window_reach},
          {"largest_step_window", t.largest_step_window},
          {"mean_step_window", t.mean_step_window}};
}

json maxima_json(const solver::Maxima& m) {
  json max = json::object();
  for (int p = 0; p < solver::kProbeCount; ++p) {
    max[solver::kProbeNames[p]] = {{"displacement_m", m.probe[p].displacement},
                                   {"velocity_m_s", m.probe[p].velocity},
                                   {"acceleration_m_s2", m.probe[p].acceleration}};
  }
  max["wheel_rail_force_max_N"] = m.wheel_rail_force_max;
  max["wheel_rail_force_min_N"] = m.wheel_rail_force_min;
  max["rail_sleeper_force_N"] = m.rail_sleeper_force;
  max["sleeper_ballast_force_N"] = m.sleeper_ballast_force;
  return max;
}

std::string default_label(const Options& o, bool out_of_core) {
  std::ostringstream label;
  label << (o.irregularity == "none" ? "smooth" : o.irregularity) << " " << io::format_real(o.length_km)
        << " km " << o.solver << (o.solver == "frontal" ? (out_of_core ? " ooc" : " in-core") : "")
        << (o.window_tolerance > 0.0 ? " windowed" : " full");
  return label.str();
}

int run_case(const Options& options) {
  const Clock::time_point process_start = Clock::now();
  const double load_at_start = load_average();
  CaseConfig made = make_case_config(options);
  const model::Config& config = made.config;
  const bool out_of_core =
      config.solver.type == model::SolverType::Frontal && config.solver.memory_budget > 0;
  if (out_of_core && !std::filesystem::is_directory(config.solver.scratch_dir)) {
    throw std::invalid_argument("--scratch-dir=" + config.solver.scratch_dir + ": not a directory");
  }

  const Clock::time_point track_start = Clock::now();
  const model::Track track(config);
  const double track_seconds = seconds_between(track_start, Clock::now());
  std::unique_ptr<solver::LinearSolver> linear_solver = solver::make_linear_solver(config.solver);
  BenchSink sink(options.probe_csv, options.envelopes_csv);
  solver::DynamicTimings timings;
  solver::RunSummary summary;
  std::string error;
  const Clock::time_point run_start = Clock::now();
  try {
    summary = solver::run_dynamic_analysis(config, track, *linear_solver, sink, {}, timings);
  } catch (const solver::NumericalFailure& e) {
    error = e.what();
    summary.status = solver::RunStatus::Failed;
    summary.steps = sink.last_step() < 0 ? 0 : sink.last_step();
    summary.solver = linear_solver->statistics();
  }
  const Clock::time_point run_end = Clock::now();
  const double wall_seconds = seconds_between(run_start, run_end);

  const std::int64_t steps = summary.steps;
  const double dt = config.time.step, speed = config.vehicle.speed;
  const double simulated_metres = static_cast<double>(steps) * dt * speed;
  const double passage_metres = static_cast<double>(made.passage_steps) * dt * speed;
  const double setup_seconds = seconds_between(run_start, sink.first_step_time());
  const double loop_seconds =
      steps > 0 ? seconds_between(sink.first_step_time(), sink.last_step_time()) : 0.0;
  const double finish_seconds = seconds_between(sink.last_step_time(), run_end);
  const double per_step = steps > 0 ? loop_seconds / static_cast<double>(steps) : 0.0;
  const bool scaled = steps != made.passage_steps;
  const double passage_seconds =
      setup_seconds + per_step * static_cast<double>(made.passage_steps) + finish_seconds;

  json line;
  line["label"] = options.label.empty() ? default_label(options, out_of_core) : options.label;
  line["status"] = summary.status == solver::RunStatus::Completed ? "completed"
                   : summary.status == solver::RunStatus::Failed  ? "failed"
                                                                  : "interrupted";
  if (!error.empty()) line["error"] = error;
  line["length_km"] = options.length_km;
  line["irregularity"] = options.irregularity;
  if (options.irregularity == "fra4") {
    line["harmonics"] = options.harmonics;
    line["seed"] = options.seed;
  }
  line["solver"] = options.solver;
  line["out_of_core"] = out_of_core;
  line["memory_budget_bytes"] = config.solver.memory_budget;
  if (out_of_core) line["scratch_dir"] = config.solver.scratch_dir;
  line["window_tolerance"] = config.solver.window_tolerance;
  line["max_steps"] = options.max_steps;
  line["set"] = options.settings;
  line["probe_csv"] = options.probe_csv;
  line["envelopes_csv"] = options.envelopes_csv;
  line["sleepers"] = made.sleepers;
  line["dofs"] = track.dofs().size();
  line["time_step_s"] = dt;
  line["speed_m_s"] = speed;
  line["steps"] = steps;
  line["passage_steps"] = made.passage_steps;
  line["simulated_metres"] = simulated_metres;
  line["passage_metres"] = passage_metres;
  line["wall_seconds"] = wall_seconds;
  line["setup_seconds"] = setup_seconds;
  line["loop_seconds"] = loop_seconds;
  line["finish_seconds"] = finish_seconds;
  line["seconds_per_step"] = per_step;
  line["loop_cpu_seconds"] = sink.loop_cpu_seconds();
  line["cpu_seconds_per_step"] = steps > 0 ? sink.loop_cpu_seconds() / static_cast<double>(steps) : 0.0;
  line["seconds_per_metre"] = simulated_metres > 0.0 ? loop_seconds / simulated_metres : 0.0;
  line["passage_seconds"] = passage_seconds;
  line["passage_scaled"] = scaled;
  line["passage_seconds_per_metre"] = passage_metres > 0.0 ? passage_seconds / passage_metres : 0.0;
  line["factorize_seconds"] = timings.factorize_seconds;
  line["solve_seconds"] = timings.solve_seconds;
  line["parse_seconds"] = made.parse_seconds;
  line["track_seconds"] = track_seconds;
  line["process_seconds"] = seconds_between(process_start, Clock::now());
  const auto [user_seconds, system_seconds] = cpu_seconds();
  line["cpu_user_seconds"] = user_seconds;
  line["cpu_system_seconds"] = system_seconds;
  line["load_average_start"] = load_at_start;
  line["load_average_end"] = load_average();
  line["segment_seconds_per_step"] = sink.segment_seconds_per_step();
  line["peak_rss_bytes"] = peak_rss_bytes();
  line["peak_rss_after_setup_bytes"] = sink.rss_after_setup();
  const solver::SolverStatistics& s = summary.solver;
  line["scratch_bytes_read"] = s.scratch_bytes_read;
  line["scratch_bytes_written"] = s.scratch_bytes_written;
  line["factor_records_read"] = s.factor_records_read;
  line["lowest_dof_solved"] = s.lowest_dof_solved;
  line["highest_dof_solved"] = s.highest_dof_solved;
  line["solver_statistics"] = statistics_json(s);
  line["timings"] = timings_json(timings);
  line["max"] = maxima_json(summary.maxima);
  line["window"] = {{"tolerance", summary.window.tolerance},
                    {"reach_dofs", summary.window.reach_dofs},
                    {"mean_dofs", summary.window.mean_dofs},
                    {"largest_dofs", summary.window.largest_dofs},
                    {"largest_dropped", summary.window.largest_dropped}};
  std::cout << line.dump() << std::endl;
  return error.empty() ? 0 : 2;
}

// ---------------------------------------------------------------------------------------------
// Comparisons

struct CsvTable {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> values;  ///< per column
  std::vector<std::string> keys;            ///< per row: the text of the leading non-numeric fields
};

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> fields;
  std::size_t begin = 0;
  while (true) {
    const std::size_t comma = line.find(',', begin);
    fields.push_back(line.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin));
    if (comma == std::string::npos) break;
    begin = comma + 1;
  }
  return fields;
}

/// Reads a CSV written by this program. `key_columns` leading columns are compared as text (the
/// envelope's field and index; the probe file's step), the others as numbers.
CsvTable read_csv(const std::string& path, std::size_t key_columns) {
  std::ifstream in(path);
  if (!in) throw std::system_error(errno, std::generic_category(), "cannot open " + path);
  CsvTable table;
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(path + ": empty");
  const std::vector<std::string> header = split(line);
  if (header.size() <= key_columns) throw std::runtime_error(path + ": no value columns");
  table.columns.assign(header.begin() + static_cast<std::ptrdiff_t>(key_columns), header.end());
  table.values.resize(table.columns.size());
  std::int64_t number = 1;
  while (std::getline(in, line)) {
    ++number;
    const std::vector<std::string> fields = split(line);
    if (fields.size() != header.size()) {
      throw std::runtime_error(path + ":" + std::to_string(number) + ": " + std::to_string(fields.size()) +
                               " fields, the header has " + std::to_string(header.size()));
    }
    std::string key;
    for (std::size_t c = 0; c < key_columns; ++c) key += fields[c] + ",";
    table.keys.push_back(key);
    for (std::size_t c = key_columns; c < fields.size(); ++c) {
      const std::string& text = fields[c];
      double value = 0.0;
      const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
      if (error != std::errc() || end != text.data() + text.size()) {
        throw std::runtime_error(path + ":" + std::to_string(number) + ": '" + text + "' is not a number");
      }
      table.values[c - key_columns].push_back(value);
    }
  }
  return table;
}

/// Per column: max |a - b| / max(|a|, |b|) over the rows (0 when both columns are all zero).
int compare_csv(const std::string& pair, const char* kind, std::size_t key_columns,
                const std::string& label) {
  const std::size_t comma = pair.find(',');
  if (comma == std::string::npos)
    throw std::invalid_argument(std::string("--compare-") + kind + "=" + pair +
                                ": expected two paths, A.csv,B.csv");
  const std::string path_a = pair.substr(0, comma), path_b = pair.substr(comma + 1);
  const CsvTable a = read_csv(path_a, key_columns), b = read_csv(path_b, key_columns);
  if (a.columns != b.columns) throw std::runtime_error(path_a + " and " + path_b + " have different columns");
  if (a.keys != b.keys) {
    throw std::runtime_error(path_a + " and " + path_b + " have different rows (" +
                             std::to_string(a.keys.size()) + " and " + std::to_string(b.keys.size()) + ")");
  }
  json columns = json::object();
  double worst = 0.0;
  std::string worst_column;
  for (std::size_t c = 0; c < a.columns.size(); ++c) {
    double difference = 0.0, peak = 0.0;
    for (std::size_t r = 0; r < a.values[c].size(); ++r) {
      const double x = a.values[c][r], y = b.values[c][r];
      // Both infinite of the same sign (an envelope never reached) count as equal.
      if (x != y) difference = std::max(difference, std::abs(x - y));
      if (std::isfinite(x)) peak = std::max(peak, std::abs(x));
      if (std::isfinite(y)) peak = std::max(peak, std::abs(y));
    }
    const double relative = difference == 0.0 ? 0.0 : (peak > 0.0 ? difference / peak : INFINITY);
    columns[a.columns[c]] = {{"max_abs_difference", difference}, {"peak", peak}, {"relative", relative}};
    if (worst_column.empty() || relative > worst) {
      worst = relative;
      worst_column = a.columns[c];
    }
  }
  json line = {{"compare", kind},
               {"label", label.empty() ? std::string(kind) : label},
               {"a", path_a},
               {"b", path_b},
               {"rows", a.keys.size()},
               {"max_relative_difference", worst},
               {"worst_column", worst_column},
               {"columns", columns}};
  std::cout << line.dump() << std::endl;
  return 0;
}

// ---------------------------------------------------------------------------------------------
// The table

std::string fixed(double value, int digits) {
  char text[64];
  std::snprintf(text, sizeof(text), "%.*f", digits, value);
  return text;
}
std::string general(double value, int digits) {
  char text[64];
  std::snprintf(text, sizeof(text), "%.*g", digits, value);
  return text;
}

/// The markdown table of a results file: one row per case line (comparison lines are listed after it).
int print_table(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::system_error(errno, std::generic_category(), "cannot open " + path);
  std::vector<json> cases, comparisons;
  std::string text;
  while (std::getline(in, text)) {
    if (text.empty()) continue;
    json line = json::parse(text);
    (line.contains("compare") ? comparisons : cases).push_back(std::move(line));
  }
  // The 1 km case of each group (same irregularity, solver, storage, tolerance), for the ratio.
  const auto group = [](const json& c) {
    return c.at("irregularity").get<std::string>() + "|" + c.at("solver").get<std::string>() + "|" +
           (c.at("out_of_core").get<bool>() ? "ooc" : "core") + "|" +
           general(c.at("window_tolerance").get<double>(), 17);
  };
  // A case that wrote CSVs (the comparison runs) is not a reference: the CSVs cost time.
  const auto wrote_csv = [](const json& c) {
    return !c.value("probe_csv", std::string()).empty() || !c.value("envelopes_csv", std::string()).empty();
  };
  std::map<std::string, double> per_step_1km;
  for (const json& c : cases) {
    if (c.at("length_km").get<double>() == 1.0 && c.at("steps").get<std::int64_t>() > 0 && !wrote_csv(c))
      per_step_1km.emplace(group(c), c.at("seconds_per_step").get<double>());
  }
  std::cout << "| case | DOFs | steps run / passage | per step ms | CPU per step ms | per step / 1 km | s "
               "per metre (passage) | "
               "passage s | setup s | factorize s | peak RSS MiB | scratch MB read (passage) | "
               "RSS above 64 MiB, bytes/DOF | status |\n";
  std::cout << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n";
  bool any_scaled = false;
  for (const json& c : cases) {
    const auto steps = c.at("steps").get<std::int64_t>();
    const auto passage = c.at("passage_steps").get<std::int64_t>();
    const auto dofs = c.at("dofs").get<std::int64_t>();
    const bool scaled = c.at("passage_scaled").get<bool>();
    any_scaled = any_scaled || scaled;
    const std::string mark = scaled ? " *" : "";
    const double per_step = c.at("seconds_per_step").get<double>();
    const auto one_km = per_step_1km.find(group(c));
    const std::string ratio = one_km != per_step_1km.end() && one_km->second > 0.0 && !wrote_csv(c)
                                  ? fixed(per_step / one_km->second, 2)
                                  : "–";
    const double scratch_read = static_cast<double>(c.at("scratch_bytes_read").get<std::uint64_t>());
    const double scratch_passage =
        steps > 0 ? scratch_read * static_cast<double>(passage) / static_cast<double>(steps) : 0.0;
    const double rss = static_cast<double>(c.at("peak_rss_bytes").get<std::uint64_t>());
    const double above = rss - 64.0 * 1048576.0;
    std::cout << "| " << c.at("label").get<std::string>() << " | " << dofs << " | " << steps << " / "
              << passage << " | " << general(per_step * 1e3, 3) << " | "
              << general(c.value("cpu_seconds_per_step", 0.0) * 1e3, 3) << " | " << ratio << " | "
              << general(c.at("passage_seconds_per_metre").get<double>(), 3) << mark << " | "
              << general(c.at("passage_seconds").get<double>(), 4) << mark << " | "
              << general(c.at("setup_seconds").get<double>(), 3) << " | "
              << general(c.at("factorize_seconds").get<double>(), 3) << " | " << fixed(rss / 1048576.0, 1)
              << " | "
              << (c.at("out_of_core").get<bool>() ? general(scratch_passage / 1e6, 4) + mark
                                                  : std::string("–"))
              << " | " << (above > 0.0 ? fixed(above / static_cast<double>(dofs), 1) : std::string("≤ 0"))
              << " | " << c.at("status").get<std::string>() << " |\n";
  }
  if (any_scaled) {
    std::cout << "\n\\* extrapolated to the whole passage from the steps run: setup + (per step) × (passage "
                 "steps) + finish; scratch bytes read scaled by passage steps / steps run.\n";
  }
  if (!comparisons.empty()) {
    std::cout << "\n| comparison | rows | max relative difference | worst quantity |\n|---|---:|---:|---|\n";
    for (const json& c : comparisons) {
      std::cout << "| " << c.value("label", c.at("compare").get<std::string>()) << " | " << c.at("rows")
                << " | " << general(c.at("max_relative_difference").get<double>(), 3) << " | "
                << c.at("worst_column").get<std::string>() << " |\n";
    }
    std::cout << "\nrelative difference: per quantity (CSV column), max over the steps (nodes) of |a − b| "
                 "divided by the quantity's peak magnitude max(|a|, |b|).\n";
  }
  return 0;
}

}  // namespace
}  // namespace dati::bench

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
