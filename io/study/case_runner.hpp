#pragma once
// `dati study run DIR [--jobs N] [--case I] [--retry-failed]` (docs/studies.md): the cases of a
// planned study, run by `dati run` in this process (one case) or in forked children (N at once).
//
// A case runs when it is pending (io/study/study_directory.hpp), or failed and --retry-failed is
// given; it is skipped when done, or running under another runner (two Slurm array tasks, or a task
// and a local runner, never run one case twice: the case's lock decides). Its run is
// `dati run DIR/base.ini --key=value ... --output.file=cases/<case>/result.h5
//  --output.summary=cases/<case>/summary.json --quiet` (no base.ini for the embedded default; the
// keys from cases/<case>/case.json: [set], the varied ones, each measured profile's absolute path),
// so its result is that of `dati run` with the same keys, dataset for dataset, and is written
// atomically (io/output_files.hpp). What the run prints goes to
// cases/<case>/log.txt (appended, one header line per attempt). A run that fails leaves
// cases/<case>/failed.json ({"case", "exit_status", "message", "host", "pid", "time"}); a completed
// run removes it. An interrupted run (exit 130) leaves the case pending. A failed case never stops
// the others.

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <string>

namespace dati::io::study {

/// How one attempt at a case ended.
struct CaseOutcome {
  enum class Kind { Completed, Failed, Interrupted, Skipped };
  Kind kind = Kind::Skipped;
  int exit_status = 0;  ///< dati run's exit status (0 when skipped)
  std::string message;  ///< the failure's line, or why it was skipped
  double seconds = 0.0;
};

/// Runs case `number` of the study in `directory` in this process, as above. `handle_signals`:
/// SIGINT / SIGTERM / SIGHUP stop the run at the end of a step (exit 130) (dati's main does).
CaseOutcome run_case(const std::filesystem::path& directory, std::int64_t number, bool retry_failed,
                     bool handle_signals);

struct LocalRunOptions {
  int jobs = 1;               ///< cases at once
  bool retry_failed = false;  ///< run the failed cases again too
  bool terminal = false;      ///< progress as one line redrawn in place (stderr is a terminal)
};

/// Runs every case to run of the study in `directory` on options.jobs forked processes, the
/// longest predicted first (manifest.json's predicted_s), with a
/// progress line on `err` (done / failed / running / total, ETA). SIGINT / SIGTERM / SIGHUP: no new
/// case starts, the running ones are asked to stop (SIGTERM: they end their step and are left
/// pending), then exit 130. Returns 0 when every case of the study is done, kExitCasesFailed when
/// one or more failed, 130 when interrupted.
int run_cases_locally(const std::filesystem::path& directory, const LocalRunOptions& options,
                      std::ostream& err);

}  // namespace dati::io::study
