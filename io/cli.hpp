#pragma once
// The dati command line.
//
//   dati run [FILE.ini] [--section.key=value ...] [--print-config] [--quiet]
//   dati --help | dati run --help | dati --version | dati --help-markdown
//
// `run` reads FILE (or, without FILE, the embedded default input: examples/paper-ice2.ini),
// applies the command-line keys (they win), validates everything, and only then creates the HDF5
// result file, runs the analysis, writes the JSON summary ([output] summary) and prints the maxima
// table (unless --quiet). --print-config prints the effective configuration as a loadable INI and
// runs nothing.
//
// Exit status (ExitStatus): 0 success; 2 input error (one line on stderr, no output file created);
// 3 numerical failure (solver::NumericalFailure, solver::NonPositivePivot); 4 I/O failure (HDF5 or
// JSON write, scratch::ScratchError); 130 interrupted; 1 anything else (an internal error).

#include <exception>
#include <iosfwd>
#include <string>
#include <vector>

namespace dati::io {

enum ExitStatus : int {
  kExitSuccess = 0,
  kExitInternalError = 1,
  kExitInputError = 2,
  kExitNumericalFailure = 3,
  kExitIoFailure = 4,
  kExitInterrupted = 130,
};

/// Runs one command. `arguments` excludes the program name. Normal output goes to `out`, progress
/// and warnings to `err`. Failures are thrown (ConfigError, IoError, solver and scratch errors);
/// report_failure turns them into a message and an exit status.
int run_cli(const std::vector<std::string>& arguments, std::ostream& out, std::ostream& err);

/// Writes the failure's one-line message to `err` ("dati: " + what) and returns its exit status.
int report_failure(const std::exception_ptr& failure, std::ostream& err) noexcept;

}  // namespace dati::io
