#pragma once
// One benchmark configuration per child process, so that each solver's peak resident set is its own.
//
// run_child() forks and execs argv[0] with argv, the child's stdout going to a pipe that the parent
// reads to the end; then wait4() gives the child's exit status and its rusage: ru_maxrss is the peak
// resident set (KiB on Linux) of the child's own image. The parent stays small (a few MiB) because,
// on Linux, the RSS of the process image replaced by exec can count towards the child's ru_maxrss.
// The child's stderr is the parent's (progress and error messages pass through).

#include <string>
#include <vector>

namespace dati::bench {

struct ChildResult {
  int exit_code = -1;           ///< exit status, or 128 + signal number if killed by a signal
  std::string output;           ///< everything the child wrote to stdout
  long max_rss_kib = 0;         ///< wait4 rusage ru_maxrss, KiB
  double user_seconds = 0.0;    ///< CPU time in user mode
  double system_seconds = 0.0;  ///< CPU time in the kernel (page faults, I/O)
  double wall_seconds = 0.0;    ///< from fork to reaped
};

/// Runs argv[0] (an executable path) with arguments argv (argv[0] included) and waits for it.
/// Throws std::system_error (naming the call) if pipe, fork or wait4 fail; an exec failure is
/// reported as exit code 127 with a message on stderr.
ChildResult run_child(const std::vector<std::string>& argv);

/// Path of the running executable (/proc/self/exe). Throws std::system_error if unreadable.
std::string self_executable();

/// Fields of /proc/self/status in KiB ("VmHWM", "VmRSS"), or -1 if absent.
long proc_status_kib(const char* field);

}  // namespace dati::bench
