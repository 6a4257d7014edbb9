#pragma once
// The study file (docs/studies.md): an INI text that names a base input and what varies.
//
//   [study]  base = FILE.ini (relative to the study file; absent: the embedded default input),
//            seed = integer >= 0 (default 1), samples = Monte Carlo samples per grid point (0: none),
//            name = a word for the Slurm job (default: the study file's stem),
//            common_draws = false | true (true: sample s draws the same values at every grid point)
//   [set]    <input key> = value         the same for every case (as `dati run --key=value` would)
//   [grid]   <input key> = values        every combination of the [grid] keys
//   [zip]    <input key> = values        lists of one length, varied together
//   [random] <input key> = distribution  drawn anew for every sample
//   [slurm]  partition, account, max_running, cases_per_task, time, memory (the job-array script)
//
// Values of [grid] and [zip]: a range `start:stop:step` (reals, stop included when it falls on the
// grid within 1e-9 of a step, step of the sign of stop - start), or a list of values separated by
// ',' (by ';' when the text holds one: the values of a key that is itself a list, "1, 2; 3, 4").
// Each value goes into the case's input as written (a range's values in shortest round-trip form).
// Distributions of [random]: normal(mean, sd), lognormal(mean, cov) (the mean and coefficient of
// variation of the value itself), uniform(a, b), and `seed` (a fresh integer seed per sample, for
// the seed of a random irregularity).
//
// Every refusal is a ConfigError "<study file>:<line>: <section.key> = <value>: <what is allowed>".

#include <cstdint>
#include <string>
#include <vector>

#include "io/config.hpp"

namespace dati::io::study {

/// Where a varied key's values come from.
enum class AxisKind { Grid, Zip, Random };
const char* axis_word(AxisKind kind);  ///< "grid" | "zip" | "random"

/// One key of [grid] or [zip] and its values, in order.
struct ListAxis {
  std::string key;                  ///< an input key, "vehicle.speed"
  std::vector<std::string> values;  ///< as they go into the case's input
  std::string origin;               ///< "study.ini:7"
};

enum class Distribution { Normal, Lognormal, Uniform, Seed };

/// One key of [random] and its distribution.
struct RandomAxis {
  std::string key;
  Distribution distribution = Distribution::Seed;
  double first = 0.0;   ///< normal: mean; lognormal: mean; uniform: a
  double second = 0.0;  ///< normal: standard deviation; lognormal: coefficient of variation; uniform: b
  std::string written;  ///< the distribution as written, for the manifest and messages
  std::string origin;
};

/// The [slurm] section: what goes into the job-array script besides the predicted time and memory.
struct SlurmOptions {
  std::string partition;            ///< empty: the cluster's default partition
  std::string account;              ///< empty: the user's default account
  std::int64_t max_running = 0;     ///< the array's concurrency limit (--array=0-N%max_running); 0: none
  std::int64_t cases_per_task = 1;  ///< cases each array task runs one after the other
  std::string time;                 ///< --time as Slurm takes it; empty: predicted
  std::string memory;               ///< --mem as Slurm takes it ("2G"); empty: predicted
};

/// A study file, read and checked key by key (the cases' inputs are checked when planned).
struct StudyFile {
  std::string name;  ///< the study file's path, for messages
  std::string job_name;
  std::string
      base;  ///< the base input's path (relative ones taken from the study file's directory); empty: embedded
  std::uint64_t seed = 1;
  std::int64_t samples = 0;
  /// Sample s draws the same values at every grid point (common random numbers: the grid points
  /// differ only by their [grid] values, which makes their comparison far less noisy); false: each
  /// case draws its own.
  bool common_draws = false;
  std::vector<Assignment> fixed;  ///< [set]: name = the input key
  std::vector<ListAxis> grid;
  std::vector<ListAxis> zip;
  std::vector<RandomAxis> random;
  SlurmOptions slurm;

  /// Grid points: the product of the [grid] lists' lengths times the [zip] lists' length.
  std::int64_t grid_points() const;
  /// Cases: grid_points() x max(samples, 1).
  std::int64_t cases() const;
};

/// The most cases a study may have.
inline constexpr std::int64_t kMaxCases = 1'000'000;

/// Reads a study file. Throws ConfigError.
StudyFile read_study_file(const InputSource& source);

/// The values of a [grid] or [zip] line (the grammar above); `refuse(reason)` is called for a
/// malformed one and must throw.
std::vector<std::string> axis_values(const std::string& text,
                                     const std::function<void(const std::string&)>& refuse);

}  // namespace dati::io::study
