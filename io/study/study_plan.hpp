#pragma once
// `dati study plan STUDY.ini -o DIR` (docs/studies.md): the cases of a study, each one's input
// validated before anything is written, and the study directory:
//
//   DIR/manifest.json         the study: axes, cases (grid point, sample, seed, varied values)
//   DIR/study.ini, base.ini   the study file and the base input as they were when planned
//   DIR/cases/<case>/input.ini  the case's effective input (a loadable INI: `dati run input.ini` in
//                             that directory gives the case's result again)
//   DIR/slurm.sbatch          the job-array script: every task runs `dati study run DIR --case I`
//
// Cases are numbered from 0: case = grid_point x max(samples, 1) + sample; the grid point runs over
// the [grid] lists in file order (the first slowest) and the [zip] lists (together, fastest).
// The directory is built under DIR.partial and renamed to DIR when complete, so a DIR that exists
// is a whole plan; planning into a DIR that is neither absent nor empty is refused.

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include "io/config.hpp"
#include "io/study/study_file.hpp"

namespace dati::io::study {

/// One varied key as the manifest and study.h5 carry it.
struct VariedKey {
  std::string key;
  AxisKind kind = AxisKind::Grid;
  std::string unit;  ///< the key's SI unit from the input schema ("" for none)
};

/// One case of a study: where it sits and what it sets.
struct StudyCase {
  std::int64_t number = 0;
  std::int64_t grid_point = 0;
  std::int64_t sample = 0;  ///< 0 without Monte Carlo
  std::uint64_t seed = 0;   ///< case_seed(study seed, number; sample with common_draws), io/study/draws.hpp
  /// The varied keys' values, in the order of varied_keys(); origin "<study>:<line>, case N".
  std::vector<Assignment> overrides;
};

/// Every varied key: the [grid] ones, the [zip] ones, then the [random] ones, each in file order.
std::vector<VariedKey> varied_keys(const StudyFile& study);

/// Case `number` (0 <= number < study.cases()).
StudyCase study_case(const StudyFile& study, std::int64_t number);

/// What a study will take, predicted from the plans of its cases (the model is stated in
/// docs/studies.md: seconds = kSecondsPerCase + kSecondsPerDofStep x DOFs x steps).
struct StudyPrediction {
  std::int64_t cases = 0;
  double cpu_seconds = 0.0;  ///< all cases
  double disk_bytes = 0.0;   ///< all cases' result files, at most (before deflate), and scratch
  std::int64_t largest_case = 0;
  double largest_seconds = 0.0;
  double largest_memory_bytes = 0.0;
  double largest_dofs = 0.0;
  double largest_steps = 0.0;
};
/// Slurm's default MaxArraySize: arrays of at most this many tasks (ids 0 .. 1000).
inline constexpr std::int64_t kDefaultMaxArraySize = 1001;
inline constexpr double kSecondsPerCase = 0.05;
inline constexpr double kSecondsPerDofStep = 6e-8;

/// The options of `dati study plan`.
struct PlanOptions {
  std::filesystem::path directory;  ///< -o DIR
  bool dry_run = false;             ///< validate and predict; write nothing
  std::string dati_path;            ///< the dati the job-array script runs (absolute)
};

/// Validates every case (exit 2 naming the case and the key on the first invalid one), predicts,
/// and unless options.dry_run writes the study directory. `base`: the base input as read. Prints a
/// summary of the plan to `out`. Throws ConfigError (input), IoError (the directory).
StudyPrediction plan_study(const StudyFile& study, const InputSource& base, const InputSource& study_text,
                           const PlanOptions& options, std::ostream& out);

/// The job-array script of a planned study in `directory` (absolute), for `prediction`.
std::string slurm_script(const StudyFile& study, const std::filesystem::path& directory,
                         const StudyPrediction& prediction, const std::string& dati_path);

}  // namespace dati::io::study
