#pragma once
// What a run will need, predicted from its Config before anything of that size is allocated or any
// file is created, and the check of those figures against the machine: physical memory, and the free
// space of the directories that get the scratch file and the result file. `dati run` makes the check
// right after the run is planned, before both the run and `--dry-run` (which prints the figures and the
// limits).
//
// Predictions (doubles, so that no count overflows on the way):
// - the factor's bytes: the solver's own analyze on two short tracks of the same cross-section (no
//   defects, irregularities or wheel defects: they change values, not the structure), extrapolated
//   linearly in the number of DOFs (the exact analyze when the track has at most kProbeSleepers
//   sleepers and kProbeElementsPerBay rail elements per bay);
// - the scratch file (frontal out of core): the factor's records packed into blocks of 1 MiB;
// - the run's vectors: kStateVectorsPerDof vectors of every DOF, kTrackFields fields along the track
//   (envelopes, snapshot, coordinates), the wheels' contact compliance matrix; an estimate (a dynamic
//   run of 100 000 sleepers, 600 000 DOFs, holds 45 MB besides its 24 MB factor; this says 58 MB);
// - the result file: io::estimate_result_bytes's upper bound (before deflate), computed in double.
//
// A figure beyond its limit is a ConfigError (exit 2), one line naming the key that drives it:
//   <source>: <section.key> = <value>: <what it would need>; <what the machine has>

#include <cstdint>
#include <string>

#include "io/config.hpp"
#include "model/parameters.hpp"
#include "solver/run_plan.hpp"

namespace dati::io {

/// The machine's figures the predictions are checked against; measured by machine_limits, or set
/// by hand (tests).
struct MachineLimits {
  std::uint64_t memory_bytes = 0;        ///< physical memory
  std::string scratch_directory;         ///< where the frontal solver's scratch file goes
  std::uint64_t scratch_free_bytes = 0;  ///< free space there for this user (statvfs f_bavail)
  std::string output_directory;          ///< the directory of output.file
  std::uint64_t output_free_bytes = 0;   ///< free space there for this user
};

/// This machine: sysconf(_SC_PHYS_PAGES) * page size; statvfs of solver.scratch_dir (empty: the
/// system temp directory) and of output.file's directory. A directory that cannot be measured (it
/// does not exist: refused later as an I/O failure) counts as unlimited.
MachineLimits machine_limits(const model::Config& config);

/// Sleepers (and rail elements per bay) up to which the factor is predicted by analyzing the whole
/// track; a larger track is extrapolated in DOFs from tracks of kProbeSleepers / 2 and kProbeSleepers
/// sleepers with at most kProbeElementsPerBay elements per bay.
inline constexpr std::int64_t kProbeSleepers = 256;
inline constexpr int kProbeElementsPerBay = 16;
inline constexpr double kStateVectorsPerDof = 10.0;
inline constexpr double kTrackFields = 4.0;

/// The figures of a run, predicted from its plan (solver/run_plan.hpp).
struct RunPrediction {
  double sleepers = 0.0;
  double rail_nodes = 0.0;
  double dofs = 0.0;
  double wheels = 0.0;
  double steps = 0.0;  ///< 0 for a static run
  bool out_of_core = false;
  double factor_bytes = 0.0;   ///< the factor, wherever it is kept
  double scratch_bytes = 0.0;  ///< out of core: the scratch file; else 0
  double state_bytes = 0.0;    ///< the run's vectors, an estimate
  double memory_bytes = 0.0;   ///< held in memory: the factor in core (memory_budget out of core) + state
  double output_bytes = 0.0;   ///< the result file, at most
};

/// `text_bytes`: the input's text and the effective configuration, which the result file keeps.
RunPrediction predict_run(const solver::RunPlan& plan, std::uint64_t text_bytes);

/// Refuses the run (ConfigError, naming the key through `sources`) when solver.memory_budget
/// exceeds the physical memory (frontal solver), when the memory it would hold does, when the
/// scratch file exceeds the free space of its directory or the result file that of its own.
void check_run_limits(const model::Config& config, const RunPrediction& prediction,
                      const MachineLimits& limits, const KeySources& sources);

/// Bytes in binary units with three significant digits: "512 B", "1.5 KiB", "23.4 GiB", "1.1 TiB".
std::string format_bytes(double bytes);

}  // namespace dati::io
