#pragma once
// `dati compare A.h5 B.h5 [--rtol R] [--atol A]`: every dataset and attribute the two result files
// have in common, recursively, compared value by value; structure differences reported.
//
// Two numbers a, b agree when |a - b| <= atol + rtol * max(|a|, |b|) (NaN agrees with NaN only);
// integers compare as exact values under the same rule; strings must be equal. A dataset or
// attribute present in one file only, or of another shape or kind (number / string), is a
// difference. The defaults rtol = atol = 0 ask for bitwise identity (the in-core and out-of-core
// frontal runs of one input must give it).
//
// Excluded, because they legitimately differ between two runs of the same case (kCompareExclusions,
// documented in docs/results-format.md): the /provenance group (versions, commit, start and end
// times, command line); /h5md/author and /h5md/creator attribute version; /input attribute name and
// /input/effective_config (output and scratch paths, memory budget); the /run attributes that
// describe how rather than what (wall_seconds, *_seconds, scratch_bytes_*, flush_interval_steps,
// and the solver's name and figures: solver, max_front, predicted_factor_bytes, factor_bytes, solves);
// and the dimension-scale bookkeeping attributes (DIMENSION_LIST, REFERENCE_LIST, CLASS, NAME),
// whose values are object addresses.
//
// A difference in a per-sleeper support dataset (/track/<key>, attribute key: the support of a
// track that varies along it) says so in its line: the two runs were made on different tracks.
//
// Memory: datasets are read in blocks of rows (at most ~4 Mi values at a time per file).

#include <cstdint>
#include <string>
#include <vector>

namespace dati::io {

struct CompareOptions {
  double rtol = 0.0;
  double atol = 0.0;
  std::size_t max_reported = 20;  ///< differences printed, worst first
};

/// One dataset or attribute that differs.
struct Difference {
  std::string object;  ///< "/observables/contact_force/value", or "/run@status" for an attribute
  std::string what;    ///< one line: why, worst index and values
  double excess =
      0.0;  ///< worst |a - b| / (atol + rtol max(|a|, |b|)) (inf if the tolerance is 0); structural = inf
  std::uint64_t differing_values = 0;
};

struct CompareResult {
  std::vector<Difference> differences;  ///< worst first
  std::uint64_t datasets_compared = 0;
  std::uint64_t attributes_compared = 0;
  std::uint64_t values_compared = 0;
  std::vector<std::string> excluded;  ///< what was skipped, by name
  bool same() const { return differences.empty(); }
};

/// The paths and attribute names skipped (see above), as documented.
const std::vector<std::string>& compare_exclusions();

/// Compares two HDF5 files. Throws IoError naming the file when one cannot be opened or read, or is
/// the result file of a run that did not end (status running: check_result_file, io/result_check.hpp).
CompareResult compare_files(const std::string& a, const std::string& b, const CompareOptions& options);

/// The report printed by `dati compare`: the verdict line, then the worst differences.
std::string format_compare_report(const std::string& a, const std::string& b, const CompareOptions& options,
                                  const CompareResult& result);

}  // namespace dati::io
