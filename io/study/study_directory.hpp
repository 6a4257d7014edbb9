#pragma once
// A planned study directory (io/study/study_plan.hpp) as the runners and the gatherer see it: its
// manifest, and the state of each case, told by the files of the case's directory alone:
//
//   running    another process holds the case's lock (flock on cases/<case>/.case.lock)
//   done       summary.json exists with status "completed" (dati publishes the summary last)
//   failed     failed.json exists (the runner writes it when a run ends with an error)
//   pending    anything else: never run, or interrupted (a summary with status "interrupted", or
//              no summary at all after a kill), which the next runner runs again
//
// Every file a runner writes is written under a temporary name and renamed (dati run's outputs,
// io/output_files.hpp; failed.json likewise), so a reader sees a whole file or none.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "io/study/study_file.hpp"

namespace dati::io::study {

inline constexpr const char* kManifestName = "manifest.json";
inline constexpr const char* kManifestFormat = "dati-study-manifest";
inline constexpr int kManifestVersion = 1;
inline constexpr const char* kCaseInput = "input.ini";
/// The keys a case's run gives `dati run` on top of the base input: {"case", "grid_point",
/// "sample", "seed", "keys": [[name, value], ...]}.
inline constexpr const char* kCaseKeys = "case.json";
inline constexpr const char* kBaseCopy = "base.ini";
inline constexpr const char* kCaseResult = "result.h5";
inline constexpr const char* kCaseSummary = "summary.json";
inline constexpr const char* kCaseLog = "log.txt";
inline constexpr const char* kCaseFailed = "failed.json";
inline constexpr const char* kCaseLock = ".case.lock";

/// "cases/000042": a case's directory relative to the study directory (six digits or more).
std::string case_directory(std::int64_t number);

/// One case as the manifest lists it.
struct ManifestCase {
  std::int64_t number = 0;
  std::int64_t grid_point = 0;
  std::int64_t sample = 0;
  std::uint64_t seed = 0;
  std::vector<std::string> values;  ///< the varied keys' values, in the order of Manifest::keys
  double predicted_s = 0.0;         ///< its predicted run time (study_plan.hpp), for the order of runs
};

/// One varied key of the manifest.
struct ManifestKey {
  std::string key;
  std::string axis;  ///< "grid" | "zip" | "random"
  std::string unit;
};

/// DIR/manifest.json.
struct Manifest {
  std::string name;  ///< the study's name (the Slurm job's)
  std::string study_file;
  std::string base;
  bool base_embedded = false;  ///< the base is the embedded default input (no base.ini is read)
  std::uint64_t seed = 0;
  std::int64_t samples = 0;
  std::int64_t grid_points = 0;
  std::vector<ManifestKey> keys;
  std::vector<ManifestCase> cases;
};

/// Reads DIR/manifest.json. Throws ConfigError when DIR is not a planned study ("not a study
/// directory"), IoError when the manifest cannot be read or is damaged.
Manifest read_manifest(const std::filesystem::path& directory);

enum class CaseState { Pending, Running, Done, Failed };
const char* state_word(CaseState state);  ///< "pending" | "running" | "done" | "failed"

/// The state of case `number` of the study in `directory` (above). `summary`, when given, receives
/// the case's summary.json as read to tell the state (null when it is absent or not whole JSON; left
/// untouched for a running case).
CaseState case_state(const std::filesystem::path& directory, std::int64_t number,
                     nlohmann::json* summary = nullptr);
/// The state the files of a case directory tell, its lock aside (done, failed or pending): what
/// the holder of the lock sees. `summary` as above.
CaseState files_state(const std::filesystem::path& case_dir, nlohmann::json* summary = nullptr);

/// The exclusive lock of one case, held while it runs (released by the destructor, or by the
/// kernel when the process dies).
class CaseLock {
 public:
  /// Tries to take the lock of the case directory `case_dir`; held() says whether it was taken.
  /// Throws IoError when the lock file cannot be created.
  explicit CaseLock(const std::filesystem::path& case_dir);
  ~CaseLock();
  CaseLock(const CaseLock&) = delete;
  CaseLock& operator=(const CaseLock&) = delete;
  bool held() const { return held_; }

 private:
  int fd_ = -1;
  bool held_ = false;
};

}  // namespace dati::io::study
