#pragma once
// `dati study gather DIR` and `dati study status DIR` (docs/studies.md).
//
// gather reads every case's summary.json and writes DIR/study.h5 (the layout is in
// docs/studies.md: /cases one row per case with its varied values, status and every maximum of the
// summary; /grid one row per grid point; /statistics per output and grid point: mean, sd, min, max,
// q05, q50, q95, q99 over the completed cases, and the fraction with loss of contact) and
// DIR/study.csv (the /cases table) and DIR/study-statistics.csv. Besides the summary's maxima the
// table has static_wheel_load_N and dynamic_amplification = max.wheel_rail_force_N.max / the
// static wheel load. Both files are written under
// temporary names and renamed. A case that is not done has NaN maxima and its state as status.
//
// Statistics: sd is the sample standard deviation (n - 1; 0 for one case); the q-quantile is the
// linear interpolation between order statistics at position q (n - 1) (numpy's default, R's type
// 7); NaN where a grid point has no completed case. Loss of contact: the smallest wheel–rail force
// of the run (max.wheel_rail_force_N.min) <= 0.

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <vector>

#include "io/study/study_directory.hpp"

namespace dati::io::study {

/// The quantile levels of /statistics.
inline constexpr double kQuantiles[] = {0.05, 0.50, 0.95, 0.99};

/// What gather found.
struct StudyCounts {
  std::int64_t total = 0, done = 0, running = 0, failed = 0, pending = 0;
  /// Counts one case in its state (and in the total).
  void count(CaseState state);
};

/// Writes DIR/study.h5, DIR/study.csv and DIR/study-statistics.csv; prints one line per file.
StudyCounts gather_study(const std::filesystem::path& directory, std::ostream& out);

/// Prints the counts (done / running / failed / pending of the total) and the failed cases with
/// their messages (the first 20).
StudyCounts print_study_status(const std::filesystem::path& directory, std::ostream& out);

/// The q-quantile of `sorted` (ascending, not empty) by linear interpolation (above).
double quantile(const std::vector<double>& sorted, double q);

}  // namespace dati::io::study
