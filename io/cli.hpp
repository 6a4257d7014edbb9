#pragma once
// The dati command line.
//
//   dati run [FILE.ini] [--section.key=value ...] [--print-config] [--dry-run] [--quiet]
//   dati report FILE.h5 | dati info FILE.h5 | dati compare A.h5 B.h5 [--rtol R] [--atol A]
//   dati --help | dati run --help | dati --version | dati --help-markdown
//
// `run` reads FILE (or, without FILE, the embedded default input: examples/paper-ice2.ini),
// applies the command-line keys (they win), validates everything, and only then creates the HDF5
// result file, runs the analysis (progress on stderr, io/progress.hpp), writes the JSON summary
// ([output] summary) and prints the maxima table (--quiet: neither progress nor table).
// --print-config prints the effective configuration as a loadable INI and runs nothing; --dry-run
// validates, prints DOFs, steps, the predicted factor, scratch and output bytes, and writes nothing.
// SIGINT / SIGTERM / SIGHUP during a run: io/signals.hpp (exit 130, status "interrupted").
// Outputs are written under temporary names and published when the run ends; a failed run's files
// are kept as `<name>.failed` beside the earlier results (io/output_files.hpp).
// `report` prints a result file's maxima table (as at the end of its run), `info` its metadata,
// `compare` the differences of two result files (io/compare.hpp).
//
// Exit status (ExitStatus): 0 success (compare: the files agree); 1 compare: the files differ;
// 2 input error (one line on stderr, no output file created; an output that is an input or that
// two outputs share; also a bad command line of report,
// info, compare); 3 numerical failure (solver::NumericalFailure, solver::NonPositivePivot); 4 I/O
// failure (HDF5, JSON or XDMF write, disk full, scratch::ScratchError; a result file that cannot be
// read, or has no maxima for report); 130 interrupted; 1 also for anything else (an internal error,
// with "internal error" in its message).

#include <cstdint>
#include <exception>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

namespace dati::io {

enum ExitStatus : int {
  kExitSuccess = 0,
  kExitInternalError = 1,
  kExitDifferent = 1,  ///< dati compare: the files differ
  kExitInputError = 2,
  kExitNumericalFailure = 3,
  kExitIoFailure = 4,
  kExitCasesFailed = 5,  ///< dati study run: one or more cases failed (each one's failed.json says why)
  kExitInterrupted = 130,
};

/// What the command line knows of the process it runs in.
struct CliEnvironment {
  bool stderr_is_terminal = false;  ///< progress as a bar (true) or as plain lines
  bool handle_signals = false;  ///< install the SIGINT / SIGTERM / SIGHUP handlers during a run (main does)
  /// Run `report`, `info` and `compare` in a child process (main does): a file that crashes the
  /// HDF5 library is then exit 4 with one line. Needs `out` / `err` to be the process's streams.
  bool isolate_readers = false;
  /// Called with every progress report of a dynamic run (step done, steps planned), after the
  /// meter. An exception it throws fails the run like any other failure: how the tests fail a run
  /// midway. Empty in main.
  std::function<void(std::int64_t, std::int64_t)> on_progress;
};

/// Runs one command. `arguments` excludes the program name. Normal output goes to `out`, progress
/// and warnings to `err`. Failures are thrown (ConfigError, IoError, solver and scratch errors);
/// report_failure turns them into a message and an exit status.
int run_cli(const std::vector<std::string>& arguments, std::ostream& out, std::ostream& err,
            const CliEnvironment& environment);
/// The same with a default environment (not a terminal, no signal handlers).
int run_cli(const std::vector<std::string>& arguments, std::ostream& out, std::ostream& err);

/// Writes the failure's one-line message to `err` ("dati: " + what) and returns its exit status.
int report_failure(const std::exception_ptr& failure, std::ostream& err) noexcept;

}  // namespace dati::io
