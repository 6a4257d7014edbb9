#pragma once
// SIGINT / SIGTERM / SIGHUP (a closed terminal, a lost SSH session) during a run, all alike:
//   first signal   sets the stop flag that RunControl::stop_requested points at: the analysis finishes
//                  its current step, the writer flushes and marks the file "interrupted", the summary
//                  is written, the scratch files go with the solver, and dati exits with 130. One
//                  line on stderr says so.
//   second signal  ends the process at once: the handler unlinks every scratch file
//                  (scratch::remove_all_scratch_files, async-signal-safe), writes one line and calls
//                  _exit(130). The result file keeps status "running" and what was flushed, under
//                  its temporary name (io/output_files.hpp); earlier results are untouched.
// SIGPIPE is ignored while the guard lives, so that writing to a closed terminal or pipe fails
// instead of killing the run.
//
// The handler's state is the one process-wide piece of state of io/: a signal handler cannot be
// handed a context. It is a set of lock-free atomics; the handler calls only write(2), unlink(2)
// (inside remove_all_scratch_files) and _exit(2).

#include <atomic>

namespace dati::io {

/// Installs the handlers for SIGINT, SIGTERM and SIGHUP (and ignores SIGPIPE) for its lifetime (restoring the
/// previous ones on destruction) and resets the stop flag. One guard at a time (a second one is
/// std::logic_error).
class InterruptGuard {
 public:
  InterruptGuard();
  ~InterruptGuard();
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

  /// The flag for RunControl::stop_requested: true once a first signal arrived.
  const std::atomic<bool>* stop_flag() const;
  /// The number of the first signal received (SIGINT, SIGTERM, SIGHUP), 0 if none.
  int signal_number() const;
};

}  // namespace dati::io
