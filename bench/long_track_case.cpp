// One case of the long-track benchmark: the run on the embedded default input, its sink (probe and
// envelope CSV files) and its JSON line (bench/long_track_bench.hpp).
#include "bench/long_track_bench.hpp"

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

/// What one run gave, besides its sink's records.
struct CaseOutcome {
  bool out_of_core = false;
  std::size_t dofs = 0;
  solver::RunSummary summary;
  solver::DynamicTimings timings;
  std::string error;  ///< of a numerical failure, else empty
  double load_at_start = 0.0, track_seconds = 0.0;
  Clock::time_point process_start, run_start, run_end;
};

/// Builds the track and runs the analysis into `sink`; a numerical failure is recorded, not thrown.
CaseOutcome run_analysis(const model::Config& config, BenchSink& sink) {
  CaseOutcome outcome;
  outcome.out_of_core = config.solver.type == model::SolverType::Frontal && config.solver.memory_budget > 0;
  if (outcome.out_of_core && !std::filesystem::is_directory(config.solver.scratch_dir)) {
    throw std::invalid_argument("--scratch-dir=" + config.solver.scratch_dir + ": not a directory");
  }
  const Clock::time_point track_start = Clock::now();
  const model::Track track(config);
  outcome.track_seconds = seconds_between(track_start, Clock::now());
  outcome.dofs = track.dofs().size();
  std::unique_ptr<solver::LinearSolver> linear_solver = solver::make_linear_solver(config.solver);
  outcome.run_start = Clock::now();
  solver::RunControl control;
  control.phase_timings = true;
  try {
    outcome.summary =
        solver::run_dynamic_analysis(config, track, *linear_solver, sink, control, outcome.timings);
  } catch (const solver::NumericalFailure& e) {
    outcome.error = e.what();
    outcome.summary.status = solver::RunStatus::Failed;
    outcome.summary.steps = sink.last_step() < 0 ? 0 : sink.last_step();
    outcome.summary.solver = linear_solver->statistics();
  }
  outcome.run_end = Clock::now();
  return outcome;
}

/// The JSON line's first part: what was run (label, status, the case's inputs and sizes).
json describe_case(const Options& options, const CaseConfig& made, const CaseOutcome& outcome) {
  const model::Config& config = made.config;
  const solver::RunSummary& summary = outcome.summary;
  json line;
  line["label"] = options.label.empty() ? default_label(options, outcome.out_of_core) : options.label;
  line["status"] = summary.status == solver::RunStatus::Completed ? "completed"
                   : summary.status == solver::RunStatus::Failed  ? "failed"
                                                                  : "interrupted";
  if (!outcome.error.empty()) line["error"] = outcome.error;
  line["length_km"] = options.length_km;
  line["irregularity"] = options.irregularity;
  if (options.irregularity == "fra4") {
    line["harmonics"] = options.harmonics;
    line["seed"] = options.seed;
  }
  line["solver"] = options.solver;
  line["out_of_core"] = outcome.out_of_core;
  line["memory_budget_bytes"] = config.solver.memory_budget;
  if (outcome.out_of_core) line["scratch_dir"] = config.solver.scratch_dir;
  line["window_tolerance"] = config.solver.window_tolerance;
  line["max_steps"] = options.max_steps;
  line["set"] = options.settings;
  line["probe_csv"] = options.probe_csv;
  line["envelopes_csv"] = options.envelopes_csv;
  line["sleepers"] = made.sleepers;
  line["dofs"] = outcome.dofs;
  line["time_step_s"] = config.time.step;
  line["speed_m_s"] = config.vehicle.speed;
  return line;
}

/// The JSON line's timing figures: the run's phases, per step and per metre, the passage estimate.
void add_timings(json& line, const CaseConfig& made, const CaseOutcome& outcome, const BenchSink& sink) {
  const std::int64_t steps = outcome.summary.steps;
  const double dt = made.config.time.step, speed = made.config.vehicle.speed;
  const double simulated_metres = static_cast<double>(steps) * dt * speed;
  const double passage_metres = static_cast<double>(made.passage_steps) * dt * speed;
  const double setup_seconds = seconds_between(outcome.run_start, sink.first_step_time());
  const double loop_seconds =
      steps > 0 ? seconds_between(sink.first_step_time(), sink.last_step_time()) : 0.0;
  const double finish_seconds = seconds_between(sink.last_step_time(), outcome.run_end);
  const double per_step = steps > 0 ? loop_seconds / static_cast<double>(steps) : 0.0;
  const double passage_seconds =
      setup_seconds + per_step * static_cast<double>(made.passage_steps) + finish_seconds;
  line["steps"] = steps;
  line["passage_steps"] = made.passage_steps;
  line["simulated_metres"] = simulated_metres;
  line["passage_metres"] = passage_metres;
  line["wall_seconds"] = seconds_between(outcome.run_start, outcome.run_end);
  line["setup_seconds"] = setup_seconds;
  line["loop_seconds"] = loop_seconds;
  line["finish_seconds"] = finish_seconds;
  line["seconds_per_step"] = per_step;
  line["loop_cpu_seconds"] = sink.loop_cpu_seconds();
  line["cpu_seconds_per_step"] = steps > 0 ? sink.loop_cpu_seconds() / static_cast<double>(steps) : 0.0;
  line["seconds_per_metre"] = simulated_metres > 0.0 ? loop_seconds / simulated_metres : 0.0;
  line["passage_seconds"] = passage_seconds;
  line["passage_scaled"] = steps != made.passage_steps;
  line["passage_seconds_per_metre"] = passage_metres > 0.0 ? passage_seconds / passage_metres : 0.0;
  line["factorize_seconds"] = outcome.timings.factorize_seconds;
  line["solve_seconds"] = outcome.timings.solve_seconds;
  line["parse_seconds"] = made.parse_seconds;
  line["track_seconds"] = outcome.track_seconds;
}

/// The JSON line's process, solver and result figures (CPU, load, RSS, scratch traffic, maxima).
void add_process_and_solver(json& line, const CaseOutcome& outcome, const BenchSink& sink) {
  line["process_seconds"] = seconds_between(outcome.process_start, Clock::now());
  const auto [user_seconds, system_seconds] = cpu_seconds();
  line["cpu_user_seconds"] = user_seconds;
  line["cpu_system_seconds"] = system_seconds;
  line["load_average_start"] = outcome.load_at_start;
  line["load_average_end"] = load_average();
  line["segment_seconds_per_step"] = sink.segment_seconds_per_step();
  line["peak_rss_bytes"] = peak_rss_bytes();
  line["peak_rss_after_setup_bytes"] = sink.rss_after_setup();
  const solver::RunSummary& summary = outcome.summary;
  const solver::SolverStatistics& s = summary.solver;
  line["scratch_bytes_read"] = s.scratch_bytes_read;
  line["scratch_bytes_written"] = s.scratch_bytes_written;
  line["factor_records_read"] = s.factor_records_read;
  line["lowest_dof_solved"] = s.lowest_dof_solved;
  line["highest_dof_solved"] = s.highest_dof_solved;
  line["solver_statistics"] = statistics_json(s);
  line["timings"] = timings_json(outcome.timings);
  line["max"] = maxima_json(summary.maxima);
  line["window"] = {{"tolerance", summary.window.tolerance},
                    {"reach_dofs", summary.window.reach_dofs},
                    {"mean_dofs", summary.window.mean_dofs},
                    {"largest_dofs", summary.window.largest_dofs},
                    {"largest_dropped", summary.window.largest_dropped}};
}

}  // namespace

int run_case(const Options& options) {
  const Clock::time_point process_start = Clock::now();
  const double load_at_start = load_average();
  const CaseConfig made = make_case_config(options);
  BenchSink sink(options.probe_csv, options.envelopes_csv);
  CaseOutcome outcome = run_analysis(made.config, sink);
  outcome.process_start = process_start;
  outcome.load_at_start = load_at_start;
  json line = describe_case(options, made, outcome);
  add_timings(line, made, outcome, sink);
  add_process_and_solver(line, outcome, sink);
  std::cout << line.dump() << std::endl;
  return outcome.error.empty() ? 0 : 2;
}

}  // namespace dati::bench
