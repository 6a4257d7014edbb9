#include "io/study/study_command.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <ostream>
#include <sstream>

#include <unistd.h>

#include "io/config/codecs.hpp"
#include "io/default_input.hpp"
#include "io/errors.hpp"
#include "io/study/case_runner.hpp"
#include "io/study/gather.hpp"
#include "io/study/study_directory.hpp"
#include "io/study/study_file.hpp"
#include "io/study/study_plan.hpp"

namespace dati::io {
namespace {

namespace fs = std::filesystem;

constexpr const char* kStudyUsage =
    "usage: dati study plan STUDY.ini -o DIR [--dry-run]\n"
    "       dati study run DIR [--jobs N] [--case I] [--retry-failed]\n"
    "       dati study gather DIR | dati study status DIR | dati study --help\n";

std::string study_help() {
  return std::string(
             "dati study: parameter sweeps and Monte Carlo studies, on this machine or a Slurm "
             "cluster.\n\n") +
         kStudyUsage +
         "\nCommands:\n"
         "  plan    validate every case of STUDY.ini and write the study directory DIR: manifest.json, one\n"
         "          effective input per case (cases/<case>/input.ini) and slurm.sbatch, a job-array script;\n"
         "          --dry-run prints the case count, predicted CPU time and disk, and writes nothing\n"
         "  run     run the cases not done yet on N processes (default: the number of cores), with "
         "progress;\n"
         "          --case I runs case I alone (what each Slurm array task does); a case done, or running\n"
         "          under another runner, is skipped; --retry-failed runs the failed cases again\n"
         "  gather  the table of every case's maxima and the statistics per grid point: DIR/study.h5,\n"
         "          DIR/study.csv, DIR/study-statistics.csv\n"
         "  status  how many cases are done, running, failed and pending; the failed ones with their error\n"
         "\nThe study file (INI; docs/studies.md):\n"
         "  [study]   base = FILE.ini        the base input, relative to the study file (absent: the "
         "embedded\n"
         "                                   default input)\n"
         "            seed = 20261218        the study seed: case I's draws come from it and I alone\n"
         "            samples = 200          Monte Carlo samples per grid point (0 or absent: none)\n"
         "            name = WORD            the Slurm job's name (default: the study file's name)\n"
         "            common_draws = true    sample s draws the same values at every grid point\n"
         "  [set]     any.input_key = value  the same in every case (as dati run --key=value)\n"
         "  [grid]    any.input_key = 20:100:5         start:stop:step (stop included), or a list: 30, 40, "
         "55.6\n"
         "                                   (';' separates the values of a key that is itself a list);\n"
         "                                   every combination of the [grid] keys is a grid point\n"
         "  [zip]     any.input_key = a, b, c          lists of one length, varied together\n"
         "  [random]  irregularity.1.seed = seed       a fresh seed per sample\n"
         "            pad.stiffness = lognormal(120e6, 0.2)   mean, coefficient of variation; also\n"
         "                                   normal(mean, sd), uniform(a, b)\n"
         "  [slurm]   partition, account, max_running (the array's concurrency limit), cases_per_task,\n"
         "            time (--time; default: predicted), memory (--mem; default: predicted)\n"
         "\nCases are numbered from 0: case = grid_point x samples + sample. Each case's input is validated\n"
         "before anything is written: an invalid case is exit 2 naming the case and the key.\n"
         "\nExit status: 0 success; 2 input error; 4 I/O failure; 5 run: one or more cases failed; 130\n"
         "interrupted (the cases not done stay pending). run --case I: the case's own dati run status.\n";
}

InputSource read_text_file(const std::string& path, const std::string& what) {
  std::error_code error;
  if (fs::is_directory(path, error)) throw ConfigError(path + ": a directory, not " + what);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path + ": cannot read " + what + ": " + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  return {path, text.str()};
}

std::string this_executable() {
  std::error_code error;
  const fs::path self = fs::read_symlink("/proc/self/exe", error);
  return error ? std::string("dati") : self.string();
}

/// The arguments after the subcommand: positional ones and --name[=value] / --name value.
struct StudyArguments {
  std::vector<std::string> positional;
  std::optional<std::string> output, jobs, case_number;
  bool dry_run = false, retry_failed = false, help = false;
};

StudyArguments parse_study_arguments(const std::string& command, const std::vector<std::string>& arguments) {
  StudyArguments parsed;
  for (std::size_t i = 0; i < arguments.size(); ++i) {
    std::string name = arguments[i], value;
    bool has_value = false;
    if (const auto equals = name.find('='); name.rfind("--", 0) == 0 && equals != std::string::npos) {
      value = name.substr(equals + 1);
      name = name.substr(0, equals);
      has_value = true;
    }
    auto take = [&](std::optional<std::string>& into) {
      if (!has_value) {
        if (i + 1 == arguments.size())
          throw ConfigError("command line: dati study " + command + ": " + name + ": expects a value");
        value = arguments[++i];
      }
      into = value;
    };
    auto allowed = [&](bool yes) {
      if (!yes)
        throw ConfigError("command line: dati study " + command + ": " + name + ": not an option of " +
                          command);
    };
    if (name == "-o" || name == "--output") {
      allowed(command == "plan");
      take(parsed.output);
    } else if (name == "--dry-run") {
      allowed(command == "plan");
      parsed.dry_run = true;
    } else if (name == "--jobs" || name == "-j") {
      allowed(command == "run");
      take(parsed.jobs);
    } else if (name == "--case") {
      allowed(command == "run");
      take(parsed.case_number);
    } else if (name == "--retry-failed") {
      allowed(command == "run");
      parsed.retry_failed = true;
    } else if (name == "--help" || name == "-h") {
      parsed.help = true;
    } else if (name.rfind("-", 0) == 0) {
      throw ConfigError("command line: dati study " + command + ": " + name +
                        ": unknown option; see dati study --help");
    } else {
      parsed.positional.push_back(arguments[i]);
    }
  }
  return parsed;
}

std::string one_positional(const std::string& command, const StudyArguments& parsed, const char* what) {
  if (parsed.positional.size() != 1)
    throw ConfigError("command line: dati study " + command + ": expected exactly one " + what + ", got " +
                      std::to_string(parsed.positional.size()));
  return parsed.positional.front();
}

std::int64_t integer_option(const std::string& name, const std::string& text, std::int64_t minimum,
                            std::int64_t maximum) {
  const std::string reason = config_detail::integer_refusal(
      config_detail::read_integer_text(text), minimum, maximum,
      "an integer in [" + std::to_string(minimum) + ", " + std::to_string(maximum) + "]");
  if (!reason.empty()) throw ConfigError("command line: " + name + " " + text + ": " + reason);
  return *config_detail::read_integer(text);
}

int plan_command(const StudyArguments& parsed, std::ostream& out) {
  const std::string path = one_positional("plan", parsed, "STUDY.ini");
  if (!parsed.output && !parsed.dry_run)
    throw ConfigError("command line: dati study plan: expected -o DIR, the study directory to write");
  const InputSource text = read_text_file(path, "a study file");
  const study::StudyFile file = study::read_study_file(text);
  const InputSource base = file.base.empty() ? InputSource{kDefaultInputName, std::string(kDefaultInputText)}
                                             : read_text_file(file.base, "the base input (study.base)");
  study::PlanOptions options;
  options.directory = parsed.output.value_or("");
  options.dry_run = parsed.dry_run;
  options.dati_path = this_executable();
  study::plan_study(file, base, text, options, out);
  return kExitSuccess;
}

int run_study_command(const StudyArguments& parsed, std::ostream& err, const CliEnvironment& environment) {
  const fs::path directory = one_positional("run", parsed, "study directory DIR");
  const study::Manifest manifest = study::read_manifest(directory);
  if (parsed.case_number) {
    if (parsed.jobs)
      throw ConfigError("command line: dati study run: --jobs and --case: expected one of them");
    const std::int64_t last = static_cast<std::int64_t>(manifest.cases.size()) - 1;
    const std::int64_t number = integer_option("--case", *parsed.case_number, 0, last);
    const study::CaseOutcome outcome =
        study::run_case(directory, number, parsed.retry_failed, environment.handle_signals);
    using Kind = study::CaseOutcome::Kind;
    err << "dati study: case " << number << ": "
        << (outcome.kind == Kind::Completed
                ? "completed in " + format_real(std::round(outcome.seconds * 1000) / 1000) + " s"
            : outcome.kind == Kind::Skipped ? "skipped: " + outcome.message
            : outcome.kind == Kind::Interrupted
                ? outcome.message
                : "failed (exit " + std::to_string(outcome.exit_status) + "): " + outcome.message)
        << "\n";
    return outcome.exit_status;
  }
  study::LocalRunOptions options;
  const long cores = ::sysconf(_SC_NPROCESSORS_ONLN);
  options.jobs = parsed.jobs ? static_cast<int>(integer_option("--jobs", *parsed.jobs, 1, 1024))
                             : static_cast<int>(cores > 0 ? cores : 1);
  options.retry_failed = parsed.retry_failed;
  options.terminal = environment.stderr_is_terminal;
  return study::run_cases_locally(directory, options, err);
}

}  // namespace

int study_command(const std::vector<std::string>& arguments, std::ostream& out, std::ostream& err,
                  const CliEnvironment& environment) {
  if (arguments.empty() || arguments.front() == "--help" || arguments.front() == "-h" ||
      arguments.front() == "help") {
    if (arguments.empty()) {
      err << kStudyUsage;
      return kExitInputError;
    }
    out << study_help();
    return kExitSuccess;
  }
  const std::string& command = arguments.front();
  const StudyArguments parsed = parse_study_arguments(command, {arguments.begin() + 1, arguments.end()});
  if (parsed.help) {
    out << study_help();
    return kExitSuccess;
  }
  if (command == "plan") return plan_command(parsed, out);
  if (command == "run") return run_study_command(parsed, err, environment);
  if (command == "gather") {
    study::gather_study(one_positional("gather", parsed, "study directory DIR"), out);
    return kExitSuccess;
  }
  if (command == "status") {
    study::print_study_status(one_positional("status", parsed, "study directory DIR"), out);
    return kExitSuccess;
  }
  throw ConfigError("command line: dati study " + command +
                    ": unknown command; expected plan, run, gather, status or --help");
}

}  // namespace dati::io
