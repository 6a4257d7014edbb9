#include "io/run_command.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <sstream>

#include <sys/wait.h>
#include <unistd.h>

#include <boost/program_options.hpp>

#include "io/compare.hpp"
#include "io/config.hpp"
#include "io/default_input.hpp"
#include "io/errors.hpp"
#include "io/hdf5_file.hpp"
#include "io/output_files.hpp"
#include "io/progress.hpp"
#include "io/report.hpp"
#include "io/result_writer.hpp"
#include "io/run_limits.hpp"
#include "io/run_validation.hpp"
#include "io/settlement_file.hpp"
#include "io/signals.hpp"
#include "io/summary.hpp"
#include "io/version.hpp"
#include "io/xdmf.hpp"
#include "model/support_profile.hpp"
#include "model/track.hpp"
#include "model/train.hpp"
#include "model/vehicle.hpp"
#include "scratch/record_store.hpp"
#include "scratch/scratch_location.hpp"
#include "solver/analysis.hpp"
#include "solver/linear_solver.hpp"
#include "solver/run_plan.hpp"
#include "solver/settlement/settlement_run.hpp"

namespace dati::io {
namespace {

namespace po = boost::program_options;

std::string run_help() {
  return std::string("dati run: run one analysis.\n\n") + kUsage +
         "\nWithout FILE the embedded default input is used (examples/paper-ice2.ini). Any key can be set on "
         "the\n"
         "command line as --section.key=value; the command line overrides the file.\n"
         "\nOptions:\n"
         "  --print-config   print the effective configuration as a loadable INI and exit without running\n"
         "  --dry-run        validate, print DOFs, steps, predicted factor, scratch and output bytes; write "
         "nothing\n"
         "  --quiet          print neither progress (stderr) nor the maxima table\n"
         "  --resume         a settlement run ([settlement]): go on from the stages in output.file, written "
         "by\n"
         "                   an earlier run of the same input (settlement.max_stages may differ)\n"
         "  --help           this text\n"
         "\nInput keys (--section.key=default [unit]):\n" +
         format_keys_help();
}

/// The arguments of `dati run` after parsing.
struct RunArguments {
  std::optional<std::string> input_file;
  std::vector<Assignment> keys;  ///< from --section.key=value, origin "command line"
  bool help = false;
  bool print_config = false;
  bool dry_run = false;
  bool quiet = false;
  bool resume = false;
};

/// The numbered sections ([irregularity.N], [defect.N]) named on the command line, so that Boost
/// knows their keys.
std::vector<std::string> numbered_sections_in(const std::vector<std::string>& arguments) {
  std::vector<std::string> names;
  for (const auto& argument : arguments) {
    if (argument.rfind("--", 0) == 0) names.push_back(argument.substr(2, argument.find('=') - 2));
  }
  return numbered_sections_of(names);
}

/// `--section.key=` (an empty value, which Boost refuses in that form) as `--section.key ""`.
std::vector<std::string> with_empty_values_apart(const std::vector<std::string>& arguments) {
  std::vector<std::string> tokens;
  for (const auto& argument : arguments) {
    if (argument.size() > 3 && argument.rfind("--", 0) == 0 && argument.back() == '=' &&
        argument.find('=') == argument.size() - 1) {
      tokens.push_back(argument.substr(0, argument.size() - 1));
      tokens.emplace_back();
    } else {
      tokens.push_back(argument);
    }
  }
  return tokens;
}

RunArguments parse_run_arguments(const std::vector<std::string>& given) {
  const std::vector<std::string> arguments = with_empty_values_apart(given);
  po::options_description flags;
  flags.add_options()("help,h", po::bool_switch(), "")("print-config", po::bool_switch(), "")(
      "dry-run", po::bool_switch(), "")("quiet", po::bool_switch(), "")("resume", po::bool_switch(), "")(
      "input-file", po::value<std::vector<std::string>>(), "");
  po::options_description all;
  all.add(flags).add(config_options(numbered_sections_in(arguments)));
  po::positional_options_description positional;
  positional.add("input-file", -1);

  po::parsed_options parsed(&all);
  try {
    parsed = po::command_line_parser(arguments)
                 .options(all)
                 .positional(positional)
                 .style(po::command_line_style::default_style & ~po::command_line_style::allow_guessing)
                 .allow_unregistered()
                 .run();
  } catch (const po::error& e) {
    throw ConfigError(std::string("command line: ") + e.what());
  }

  RunArguments result;
  for (const auto& option : parsed.options) {
    const std::string value = option.value.empty() ? "" : option.value.front();
    if (option.string_key == "input-file") {
      if (result.input_file) {
        throw ConfigError("command line: " + value + ": a second input file (the first is " +
                          *result.input_file + "); expected at most one FILE.ini");
      }
      result.input_file = value;
    } else if (option.string_key == "help") {
      result.help = true;
    } else if (option.string_key == "print-config") {
      result.print_config = true;
    } else if (option.string_key == "dry-run") {
      result.dry_run = true;
    } else if (option.string_key == "quiet") {
      result.quiet = true;
    } else if (option.string_key == "resume") {
      result.resume = true;
    } else if (option.unregistered && option.string_key.find('.') == std::string::npos) {
      const std::string shown =
          option.original_tokens.empty() ? option.string_key : option.original_tokens.front();
      throw ConfigError(
          "command line: " + shown +
          ": unknown option; expected FILE.ini, --print-config, --dry-run, --quiet, --resume, --help "
          "or --section.key=value");
    } else {
      // An input key; unknown ones (unregistered) are refused by build_config with a suggestion.
      result.keys.push_back({option.string_key, value, "command line"});
    }
  }
  return result;
}

InputSource read_input(const std::optional<std::string>& path) {
  if (!path) return {kDefaultInputName, std::string(kDefaultInputText)};
  std::error_code error;
  if (std::filesystem::is_directory(*path, error)) {
    throw ConfigError(*path + ": a directory, not an input file; expected FILE.ini");
  }
  std::ifstream in(*path, std::ios::binary);
  if (!in) throw ConfigError(*path + ": cannot read the input file: " + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ConfigError(*path + ": cannot read the input file: " + std::strerror(errno));
  return {*path, text.str()};
}

std::string quoted_command_line(const std::vector<std::string>& arguments) {
  std::string line = "dati";
  for (const auto& argument : arguments) {
    const bool plain = !argument.empty() && argument.find_first_of(" \t\"'\\$") == std::string::npos;
    line += " " + (plain ? argument : "'" + argument + "'");
  }
  return line;
}

/// The run's outputs under their final names.
OutputPaths output_paths(const model::Config& config) {
  return {config.output.file, config.output.summary, xdmf_path_for(config.output.file)};
}

/// The files the run reads, which no output may overwrite.
std::vector<InputPath> input_paths(const model::Config& config, const InputSource& input) {
  std::vector<InputPath> inputs;
  if (input.name != kDefaultInputName) inputs.push_back({input.name, "the input file"});
  for (const auto& section : config.irregularities) {
    if (!section.file.empty()) inputs.push_back({section.file, section.name + ".file"});
  }
  return inputs;
}

/// Passes everything to the HDF5 writer and remembers the layout and the steps, for the report.
class RecordingSink : public solver::ResultSink {
 public:
  explicit RecordingSink(solver::ResultSink& target) : target_(target) {}
  void begin(const solver::RunLayout& layout) override {
    layout_ = layout;
    target_.begin(layout);
  }
  void static_field(const solver::TrackField& field) override {
    static_peaks_ = io::static_peaks(field, layout_);
    target_.static_field(field);
  }
  void step(const solver::StepRecord& record) override {
    target_.step(record);
    ++steps_;
  }
  void snapshot(std::int64_t step, double time, const solver::TrackField& field) override {
    target_.snapshot(step, time, field);
  }
  void envelopes(const solver::Envelopes& envelopes) override { target_.envelopes(envelopes); }
  void end(const solver::RunSummary& summary) override { target_.end(summary); }
  const solver::RunLayout& layout() const { return layout_; }
  std::int64_t steps() const { return steps_; }
  const std::optional<StaticPeaks>& static_peaks() const { return static_peaks_; }

 private:
  solver::ResultSink& target_;
  solver::RunLayout layout_;
  std::int64_t steps_ = 0;
  std::optional<StaticPeaks> static_peaks_;
};

/// The solver of a run, built once everything that can refuse the input was checked and the run
/// planned; the outputs' paths are checked here, before the first file is created.
std::unique_ptr<solver::LinearSolver> prepare_run(const model::Config& config, const InputSource& input) {
  std::unique_ptr<solver::LinearSolver> linear_solver;
  try {
    linear_solver = solver::make_linear_solver(config.solver);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(input.name + ": " + e.what());
  }
  check_output_paths(output_paths(config), input_paths(config, input));
  if (config.solver.type == model::SolverType::Frontal && config.solver.memory_budget > 0 &&
      !config.solver.scratch_dir.empty()) {
    std::error_code error;
    if (!std::filesystem::is_directory(config.solver.scratch_dir, error)) {
      throw IoError("solver.scratch_dir = " + config.solver.scratch_dir + ": not a directory");
    }
    // A tmpfs directory is refused here, before any file exists (ScratchError naming the fix).
    (void)scratch::resolve_scratch_directory(config.solver.scratch_dir);
  }
  return linear_solver;
}

/// A number as the dry run shows it (6 significant digits: "9.6e+08", "0.5", "100").
std::string short_number(double value) {
  std::ostringstream text;
  text << value;
  return text.str();
}

/// The sleepers with lo <= x <= hi (positions within 1e-9 m of a bound count as on it), as
/// [first, last); first == last when none.
std::pair<std::size_t, std::size_t> sleepers_within(const std::vector<double>& x, double lo, double hi) {
  constexpr double kSlack = 1e-9;
  std::size_t first = 0, last = x.size();
  while (first < x.size() && x[first] < lo - kSlack) ++first;
  while (last > first && x[last - 1] > hi + kSlack) --last;
  return {first, last};
}

/// One line per [zone.N], [field.N] and the supports file: where each acts, on which sleepers, with
/// which values.
std::string support_lines(const model::Config& config, const model::SupportProfile& profile) {
  std::vector<double> x = profile.positions();
  if (x.empty()) {
    x.resize(static_cast<std::size_t>(std::max<std::int64_t>(config.track.sleepers, 0)));
    for (std::size_t i = 0; i < x.size(); ++i) x[i] = static_cast<double>(i) * config.track.sleeper_spacing;
  }
  const double length = x.empty() ? 0.0 : x.back();
  auto sleepers = [&x](double lo, double hi) {
    const auto [first, last] = sleepers_within(x, lo, hi);
    return first == last ? std::string("no sleeper")
                         : "sleepers " + std::to_string(first) + " to " + std::to_string(last - 1);
  };
  std::ostringstream out;
  for (const model::ZoneParams& zone : config.zones) {
    out << zone.name << ": " << short_number(zone.start) << " to " << short_number(zone.end) << " m, ramps "
        << short_number(zone.ramp_in) << " m / " << short_number(zone.ramp_out) << " m, "
        << sleepers(zone.start, zone.end) << ":";
    const char* separator = " ";
    for (const auto& [key, value] : zone.values) {
      out << separator << model::support_key_name(key) << " = " << short_number(value) << " "
          << model::support_key_unit(key);
      separator = ", ";
    }
    if (zone.values.empty()) out << " no support key";
    out << "\n";
  }
  for (const model::SupportFieldParams& field : config.fields) {
    const double mean = field.mean.value_or(model::uniform_support_value(config, field.key));
    const double lo = field.start.value_or(0.0);
    const double hi = field.end.value_or(length);
    const auto [first, last] = sleepers_within(x, lo, hi);
    out << field.name << ": " << model::support_key_name(field.key) << " "
        << (field.distribution == model::FieldDistribution::Lognormal ? "lognormal" : "normal") << ", mean "
        << short_number(mean) << " " << model::support_key_unit(field.key) << ", cov "
        << short_number(field.cov) << ", correlation length " << short_number(field.correlation_length)
        << " m, seed " << field.seed << ", " << short_number(lo) << " to " << short_number(hi) << " m ("
        << (last - first) << (last - first == 1 ? " sleeper" : " sleepers") << ")\n";
  }
  if (const auto& table = config.support_table) {
    out << "supports_file: " << table->file << ": " << table->position.size()
        << (table->position.size() == 1 ? " row" : " rows") << " at "
        << (table->by_sleeper ? "sleepers " : "x ") << short_number(table->position.front()) << " to "
        << short_number(table->position.back()) << (table->by_sleeper ? "" : " m") << ", columns";
    const char* separator = " ";
    for (const auto& [key, column] : table->columns) {
      out << separator << model::support_key_name(key);
      separator = ", ";
    }
    out << "\n";
  }
  return out.str();
}

/// `dati run --dry-run`: the figures of the run, nothing written. "name: value" lines. `limits`: what
/// check_run_limits checked the run against (run_command, before this).
int dry_run(const solver::RunPlan& plan, const InputSource& input, const MachineLimits& limits,
            const RunPrediction& prediction, std::ostream& out) {
  const model::Config& config = plan.config;
  const std::unique_ptr<solver::LinearSolver> linear_solver = prepare_run(config, input);
  const bool dynamic = plan.dynamic();
  const std::int64_t steps = plan.steps;
  solver::analyze_track(plan.track, *linear_solver);
  const solver::SolverStatistics statistics = linear_solver->statistics();
  std::uint64_t scratch_bytes = 0;
  std::filesystem::path scratch_dir;
  const solver::FactorStorage storage = linear_solver->factor_storage();
  const bool out_of_core = storage.out_of_core;
  if (out_of_core) {
    scratch_bytes = storage.predicted_scratch_bytes;
    scratch_dir = storage.directory;
  }
  const std::int64_t snapshots = plan.snapshots();
  const solver::RunLayout layout = plan.layout();
  const std::string effective = format_config(config);
  const std::uint64_t output_bytes = estimate_result_bytes(
      layout, snapshots, input.text.size() + effective.size(), config.output.record_interval);

  out << "dati run --dry-run: " << input.name << " is valid; nothing was written\n";
  out << "analysis: " << (dynamic ? "dynamic" : "static") << "\n";
  out << "dofs: " << layout.dofs << "\n";
  out << "steps: " << steps << "\n";
  if (dynamic) out << "time_step_s: " << format_real(config.time.step) << "\n";
  out << "solver: " << statistics.name << (out_of_core ? " (out of core)" : " (in core)") << "\n";
  out << "max_front: " << statistics.max_front << "\n";
  out << "predicted_factor_bytes: " << statistics.predicted_factor_bytes << "\n";
  out << "scratch_bytes: " << scratch_bytes;
  if (out_of_core) {
    out << " (in " << scratch_dir.string() << ")";
  }
  out << "\n";
  out << "snapshots: " << snapshots << "\n";
  out << "output_file: " << config.output.file << "\n";
  out << "output_bytes: " << output_bytes << " (at most; deflate makes the file smaller)\n";
  // What check_run_limits compared (io/run_limits.hpp); memory_needed is an estimate.
  out << "memory_needed_bytes: " << static_cast<std::uint64_t>(prediction.memory_bytes)
      << (out_of_core ? " (solver.memory_budget + the run's vectors)"
                      : " (the in-core factor + the run's vectors)")
      << "\n";
  out << "memory_limit_bytes: " << limits.memory_bytes << " (physical memory)\n";
  if (out_of_core) {
    out << "scratch_free_bytes: " << limits.scratch_free_bytes << " (in " << limits.scratch_directory
        << ")\n";
  }
  out << "output_free_bytes: " << limits.output_free_bytes << " (in "
      << (limits.output_directory.empty() ? "." : limits.output_directory) << ")\n";
  out << support_lines(config, plan.track.supports());
  if (const auto& settlement = config.settlement) {
    out << "settlement: " << model::settlement_law_name(settlement->law) << ", " << settlement->passages
        << " passages in at most " << settlement->max_stages
        << " stages; each stage runs the passage above once\n";
  }
  return kExitSuccess;
}

/// The failure path of a run: marks the result failed, writes the failed summary, and publishes
/// this run's files under their `.failed` names (earlier results stay). Returns the line that says
/// where they are. Never throws.
std::string keep_failed_run(const model::Config& config, const std::string& reason, Hdf5ResultWriter& writer,
                            RunOutputs& outputs, RunReport& report) noexcept {
  try {
    writer.fail(reason);
    writer.close();
  } catch (const std::exception&) {
    // The original failure is the one to report.
  }
  const OutputPaths& temporary = outputs.temporary_paths();
  const OutputPaths kept = outputs.published_paths(true);
  try {
    writer.write_xdmf(temporary.xdmf, std::filesystem::path(kept.result).filename().string());
  } catch (const std::exception&) {
    // The snapshots in the HDF5 file remain usable without it.
  }
  if (!config.output.summary.empty()) {
    report.status = "failed";
    report.error = reason;
    report.output_file = kept.result;
    try {
      write_summary(temporary.summary, summary_json(config, report));
    } catch (const std::exception&) {
      // As above.
    }
  }
  try {
    outputs.publish(true);
    return "this run's files are kept as " + kept.result +
           (config.output.summary.empty() ? "" : " and " + kept.summary) +
           "; earlier results under the final names are untouched";
  } catch (const std::exception& e) {
    return e.what();
  }
}

int execute_run(const solver::RunPlan& plan, const InputSource& input,
                const std::vector<std::string>& arguments, bool quiet, std::ostream& out, std::ostream& err,
                const CliEnvironment& environment) {
  const auto started = std::chrono::steady_clock::now();
  auto elapsed = [&started] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  };

  const model::Config& config = plan.config;
  const std::unique_ptr<solver::LinearSolver> linear_solver = prepare_run(config, input);
  if (const std::string note = linear_solver->factor_storage().note; !note.empty())
    err << "note: " << note << '\n';

  // Checked and locked before anything is created; written under temporary names, published at
  // the end (io/output_files.hpp).
  RunOutputs outputs(output_paths(config), input_paths(config, input));
  for (const std::string& stale : outputs.stale_partials())
    err << "dati: replaced " << stale << ", left by an earlier run on these outputs that did not end\n";
  const OutputPaths& temporary = outputs.temporary_paths();

  // SIGINT / SIGTERM / SIGHUP from here on: finish the step, write everything, exit 130.
  std::optional<InterruptGuard> interrupts;
  if (environment.handle_signals) interrupts.emplace();
  ProgressMeter progress(err, ProgressMeter::style_for(environment.stderr_is_terminal, quiet));
  solver::RunControl control;
  if (interrupts) control.stop_requested = interrupts->stop_flag();
  control.progress = [&progress, &environment](std::int64_t step, std::int64_t steps) {
    progress.update(step, steps);
    if (environment.on_progress) environment.on_progress(step, steps);
  };

  ResultProvenance provenance{input.name, input.text, format_config(config), quoted_command_line(arguments)};
  Hdf5ResultWriter writer(temporary.result, provenance, kChunkSteps, config.output.record_interval,
                          static_cast<int>(config.output.compression));
  RecordingSink sink(writer);

  RunReport report;
  report.input_name = input.name;
  report.output_file = config.output.file;
  try {
    report.summary = solver::run_analysis(plan, *linear_solver, sink, control);
    progress.finish();
    writer.close();
    writer.write_xdmf(temporary.xdmf, std::filesystem::path(config.output.file).filename().string());
    report.layout = sink.layout();
    report.static_peaks = sink.static_peaks();
    report.status = status_word(report.summary.status);
    report.wall_seconds = elapsed();
    report.peak_rss_bytes = peak_rss_bytes();
    if (!config.output.summary.empty()) write_summary(temporary.summary, summary_json(config, report));
    outputs.publish(false);
  } catch (const std::exception& e) {
    progress.finish();
    report.layout = sink.layout();
    report.summary.steps = sink.steps();
    report.summary.solver = linear_solver->statistics();
    report.wall_seconds = elapsed();
    report.peak_rss_bytes = peak_rss_bytes();
    throw RunFailed(std::current_exception(), keep_failed_run(config, e.what(), writer, outputs, report));
  }
  if (!quiet) out << format_maxima_table(report);
  if (const std::string note = window_note(report.summary, report.layout.dofs); !note.empty() && !quiet)
    err << note << '\n';
  return report.summary.status == solver::RunStatus::Interrupted ? kExitInterrupted : kExitSuccess;
}

/// Receives the stages of a settlement run: the file rewritten whole after each one
/// (io/settlement_file.hpp), and the last history kept for the summary of a run that fails.
class SettlementFileSink : public solver::SettlementSink {
 public:
  SettlementFileSink(std::string path, ResultProvenance provenance, model::SettlementParams params)
      : path_(std::move(path)), provenance_(std::move(provenance)), params_(std::move(params)) {}
  void stage(const solver::SettlementHistory& history) override {
    write_settlement_file(path_, history, provenance_, params_);
    last_ = history;
  }
  const solver::SettlementHistory& last() const { return last_; }

 private:
  std::string path_;
  ResultProvenance provenance_;
  model::SettlementParams params_;
  solver::SettlementHistory last_;
};

/// The stages of an earlier run of the same input in `path`, for --resume. ConfigError when there is
/// no such file or its input differs (one line naming the key).
SettlementFile read_resumed_run(const std::string& path, const std::string& effective_config) {
  std::error_code error;
  if (!std::filesystem::exists(path, error)) {
    throw ConfigError("command line: --resume: output.file = " + path +
                      " does not exist; expected the file of an earlier settlement run of this input");
  }
  SettlementFile stored = read_settlement_file(path);
  if (const std::string difference = settlement_config_difference(stored.effective_config, effective_config);
      !difference.empty()) {
    throw ConfigError("command line: --resume: " + path + " holds a run of another input: " + difference +
                      "; expected the same input (only settlement.max_stages may differ)");
  }
  return stored;
}

/// `dati run` of a settlement run ([settlement]): solver::run_settlement, the file rewritten after
/// each stage under its final name (an interrupted or failed run leaves its last whole stage there,
/// which --resume goes on from), the summary written and published at the end.
int execute_settlement_run(const solver::RunPlan& plan, const InputSource& input,
                           const std::vector<std::string>& arguments, bool quiet, bool resume,
                           std::ostream& out, std::ostream& err, const CliEnvironment& environment) {
  const auto started = std::chrono::steady_clock::now();
  auto elapsed = [&started] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  };
  const model::Config& config = plan.config;
  const model::SettlementParams& params = *config.settlement;
  (void)prepare_run(config, input);  // the solver's settings and the outputs' paths, before any file

  RunOutputs outputs(output_paths(config), input_paths(config, input));
  for (const std::string& stale : outputs.stale_partials())
    err << "dati: replaced " << stale << ", left by an earlier run on these outputs that did not end\n";
  const std::string effective = format_config(config);
  std::optional<SettlementFile> resumed;
  if (resume) {
    resumed = read_resumed_run(config.output.file, effective);
    if (!quiet) {
      err << "dati: resuming from " << config.output.file << ": " << resumed->history.stages.size()
          << " stages, " << resumed->history.passages() << " of " << params.passages << " passages\n";
    }
  }

  std::optional<InterruptGuard> interrupts;
  if (environment.handle_signals) interrupts.emplace();
  const ProgressMeter::Style style = ProgressMeter::style_for(environment.stderr_is_terminal, quiet);
  // Each stage's passage has a bar of its own on a terminal; in a log, one line per stage.
  std::optional<ProgressMeter> progress;
  solver::RunControl control;
  if (interrupts) control.stop_requested = interrupts->stop_flag();
  control.progress = [&progress, &environment](std::int64_t step, std::int64_t steps) {
    if (progress) progress->update(step, steps);
    if (environment.on_progress) environment.on_progress(step, steps);
  };
  solver::SettlementRunOptions options;
  options.stage_started = [&](std::size_t stage, std::int64_t passages) {
    if (progress) progress->finish();
    if (style != ProgressMeter::Style::None) {
      err << "dati: settlement stage " << stage << ", " << passages << " of " << params.passages
          << " passages done\n";
    }
    progress.reset();
    if (style == ProgressMeter::Style::Bar) progress.emplace(err, style);
  };

  const ResultProvenance provenance{input.name, input.text, effective, quoted_command_line(arguments)};
  SettlementFileSink sink(config.output.file, provenance, params);
  const OutputPaths& temporary = outputs.temporary_paths();
  SettlementRunReport report;
  report.input_name = input.name;
  report.output_file = config.output.file;
  try {
    report.history =
        solver::run_settlement(config, sink, control, resumed ? &resumed->history : nullptr, options);
    if (progress) progress->finish();
    const bool interrupted = interrupts && interrupts->signal_number() != 0 && !report.history.complete;
    report.status = interrupted ? "interrupted" : "completed";
    report.wall_seconds = elapsed();
    report.peak_rss_bytes = peak_rss_bytes();
    if (!config.output.summary.empty())
      write_summary(temporary.summary, settlement_run_summary_json(config, report));
    outputs.publish(false);
    if (!quiet) {
      SettlementFile shown;
      shown.history = report.history;
      shown.law = model::settlement_law_name(params.law);
      shown.coupled = params.coupled;
      shown.passages_planned = params.passages;
      shown.max_increment = params.max_increment;
      out << format_settlement_table(shown);
    }
    if (!report.history.complete && !interrupted && !quiet) {
      err << "dati: settlement.max_stages = " << params.max_stages << " reached with "
          << report.history.passages() << " of " << params.passages
          << " passages; `dati run --resume` with a larger max_stages goes on\n";
    }
    return interrupted ? kExitInterrupted : kExitSuccess;
  } catch (const std::exception& e) {
    if (progress) progress->finish();
    report.history = sink.last();
    report.status = "failed";
    report.error = e.what();
    report.wall_seconds = elapsed();
    report.peak_rss_bytes = peak_rss_bytes();
    std::string note;
    try {
      if (!config.output.summary.empty())
        write_summary(temporary.summary, settlement_run_summary_json(config, report));
      outputs.publish(true);
      note = report.history.stages.empty()
                 ? "no stage was completed; earlier files under the final names are untouched"
                 : config.output.file + " holds the " + std::to_string(report.history.stages.size()) +
                       " stages completed (dati run --resume goes on from them)";
      if (!config.output.summary.empty())
        note += "; the summary is kept as " + outputs.published_paths(true).summary;
    } catch (const std::exception& inner) {
      note = inner.what();
    }
    throw RunFailed(std::current_exception(), note);
  }
}

}  // namespace

int run_command(const std::vector<std::string>& arguments, std::ostream& out, std::ostream& err,
                const CliEnvironment& environment) {
  const RunArguments parsed = parse_run_arguments(arguments);
  if (parsed.help) {
    out << run_help();
    return kExitSuccess;
  }
  const InputSource input = read_input(parsed.input_file);
  // The keys, then the run plan: every rule that can refuse the input (io/run_validation.hpp).
  const KeySources sources(input, parsed.keys);
  const std::unique_ptr<const solver::RunPlan> plan = plan_run(parse_config(input, parsed.keys), sources);
  const model::Config& config = plan->config;
  if (parsed.print_config) {
    out << format_config(config);
    return kExitSuccess;
  }
  // The run's sizes against the machine, before anything of their size is allocated or created.
  const MachineLimits limits = machine_limits(config);
  const RunPrediction prediction = predict_run(*plan, input.text.size() + format_config(config).size());
  check_run_limits(config, prediction, limits, sources);
  if (parsed.resume && !config.settlement) {
    throw ConfigError(
        "command line: --resume: only for a settlement run ([settlement]); expected no --resume");
  }
  if (parsed.dry_run) return dry_run(*plan, input, limits, prediction, out);
  std::vector<std::string> full{"run"};
  full.insert(full.end(), arguments.begin(), arguments.end());
  if (config.settlement) {
    return execute_settlement_run(*plan, input, full, parsed.quiet, parsed.resume, out, err, environment);
  }
  return execute_run(*plan, input, full, parsed.quiet, out, err, environment);
}

}  // namespace dati::io
