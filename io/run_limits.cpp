#include "io/run_limits.hpp"

#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <stdexcept>

#include "io/result_writer.hpp"
#include "model/track.hpp"
#include "model/train.hpp"
#include "model/vehicle.hpp"
#include "solver/linear_solver.hpp"
#include "solver/results.hpp"
#include "solver/run_plan.hpp"

namespace dati::io {
namespace {

constexpr std::uint64_t kUnlimited = std::numeric_limits<std::uint64_t>::max();

/// Free bytes of the file system holding `directory` for an unprivileged user; kUnlimited when it
/// cannot be measured.
std::uint64_t free_bytes(const std::string& directory) {
  struct statvfs figures {};
  if (statvfs(directory.c_str(), &figures) != 0) return kUnlimited;
  return static_cast<std::uint64_t>(figures.f_bavail) * static_cast<std::uint64_t>(figures.f_frsize);
}

/// The solver's figures for the track of `config` shortened to `sleepers` sleepers, without the
/// features that change values only (defects, irregularities, wheel defects, the support that
/// varies along the line: zones, fields, the supports file).
struct Probe {
  double dofs = 0.0;
  double factor_bytes = 0.0;
  double chunks = 0.0;           ///< frontal: records of the factor
  double record_capacity = 0.0;  ///< frontal: bytes of factor one record holds
};

Probe probe_solver(const model::Config& config, std::int64_t sleepers, int elements_per_bay) {
  model::Config shortened = config;
  shortened.track.sleepers = sleepers;
  shortened.track.elements_per_bay = elements_per_bay;
  shortened.defects.clear();
  shortened.irregularities.clear();
  shortened.wheel_defects.clear();
  shortened.zones.clear();
  shortened.fields.clear();
  shortened.support_table.reset();
  shortened.solver.memory_budget = 0;  // analyze in core; the factor's layout is the same
  const model::Track track(shortened);
  const std::unique_ptr<solver::LinearSolver> linear = solver::make_linear_solver(shortened.solver);
  solver::analyze_track(track, *linear);
  Probe probe;
  probe.dofs = static_cast<double>(track.dofs().size());
  probe.factor_bytes = static_cast<double>(linear->statistics().predicted_factor_bytes);
  const solver::FactorStorage storage = linear->factor_storage();
  probe.chunks = static_cast<double>(storage.predicted_records);
  probe.record_capacity = static_cast<double>(storage.record_capacity);
  return probe;
}

/// io::estimate_result_bytes in double (the same terms), for sizes whose RunLayout is not built.
double result_bytes(const model::Config& config, const RunPrediction& p, double snapshots,
                    double vehicle_dofs, std::uint64_t text_bytes) {
  const double rail = p.rail_nodes;
  const double sleepers = p.sleepers;
  const double field = rail + 2.0 * sleepers;
  double values = rail + sleepers;
  if (config.analysis.type == model::AnalysisType::Static) {
    values += field;
  } else {
    const double per_step = 2.0 + 3.0 * p.wheels + 3.0 * vehicle_dofs + 3.0 * solver::kProbeCount + 2.0;
    const double rows =
        static_cast<double>(recorded_rows(static_cast<std::int64_t>(p.steps), config.output.record_interval));
    values += rows * per_step + 2.0 * field + p.wheels + vehicle_dofs;
    if (snapshots > 0.0) {
      values += snapshots * (2.0 + field);
      values += 3.0 * rail + 6.0 * sleepers;
      values += 2.0 * (rail - 1.0) + sleepers;
    }
  }
  return 8.0 * values + static_cast<double>(text_bytes) + static_cast<double>(kMetadataAllowanceBytes);
}

std::string shown_directory(const std::string& directory) {
  return directory.empty() ? "." : directory;
}

}  // namespace

std::string format_bytes(double bytes) {
  static constexpr const char* kUnits[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  std::size_t unit = 0;
  double shown = bytes;
  while (shown >= 1024.0 && unit + 1 < std::size(kUnits)) {
    shown /= 1024.0;
    ++unit;
  }
  char text[64];
  if (unit == 0) {
    std::snprintf(text, sizeof text, "%.0f B", shown);
  } else {
    std::snprintf(text, sizeof text,
                  shown < 10.0    ? "%.2f %s"
                  : shown < 100.0 ? "%.1f %s"
                                  : "%.0f %s",
                  shown, kUnits[unit]);
  }
  return text;
}

MachineLimits machine_limits(const model::Config& config) {
  MachineLimits limits;
  const long pages = sysconf(_SC_PHYS_PAGES);
  const long page_bytes = sysconf(_SC_PAGE_SIZE);
  limits.memory_bytes = pages > 0 && page_bytes > 0
                            ? static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page_bytes)
                            : kUnlimited;
  std::error_code error;
  limits.scratch_directory = config.solver.scratch_dir.empty()
                                 ? std::filesystem::temp_directory_path(error).string()
                                 : config.solver.scratch_dir;
  limits.scratch_free_bytes = free_bytes(limits.scratch_directory);
  limits.output_directory = std::filesystem::path(config.output.file).parent_path().string();
  limits.output_free_bytes = free_bytes(shown_directory(limits.output_directory));
  return limits;
}

RunPrediction predict_run(const solver::RunPlan& plan, std::uint64_t text_bytes) {
  const model::Config& config = plan.config;
  RunPrediction p;
  const model::TrackCounts counts = model::track_counts(config);
  p.sleepers = counts.sleepers;
  p.rail_nodes = counts.rail_nodes;
  p.dofs = counts.dofs;
  const bool dynamic = plan.dynamic();
  const model::TrainModel& train = plan.train;
  p.wheels = static_cast<double>(train.wheels.size());
  p.steps = static_cast<double>(plan.steps);
  p.out_of_core = config.solver.type == model::SolverType::Frontal && config.solver.memory_budget > 0;

  // The factor: analyzed whole on a short track, else extrapolated in DOFs from two short tracks
  // (with at most kProbeElementsPerBay rail elements per bay).
  model::SolverParams frontal;
  frontal.type = model::SolverType::Frontal;
  const auto block_bytes =
      static_cast<std::size_t>(solver::make_linear_solver(frontal)->factor_storage().record_bytes);
  double chunks = 0.0;
  const int probe_elements = std::min(config.track.elements_per_bay, kProbeElementsPerBay);
  if (config.track.sleepers <= kProbeSleepers && probe_elements == config.track.elements_per_bay) {
    const Probe whole = probe_solver(config, config.track.sleepers, probe_elements);
    p.factor_bytes = whole.factor_bytes;
    chunks = whole.chunks;
  } else {
    const Probe small = probe_solver(config, kProbeSleepers / 2, probe_elements);
    const Probe large = probe_solver(config, kProbeSleepers, probe_elements);
    const double per_dof = (large.factor_bytes - small.factor_bytes) / (large.dofs - small.dofs);
    p.factor_bytes = large.factor_bytes + per_dof * (counts.dofs - large.dofs);
    chunks = large.record_capacity > 0.0 ? std::ceil(p.factor_bytes / large.record_capacity) + 1.0 : 0.0;
  }
  if (p.out_of_core) p.scratch_bytes = chunks * static_cast<double>(block_bytes);

  const double field = counts.rail_nodes + 2.0 * counts.sleepers;
  p.state_bytes = 8.0 * (kStateVectorsPerDof * counts.dofs + kTrackFields * field + p.wheels * p.wheels);
  p.memory_bytes =
      (p.out_of_core ? static_cast<double>(config.solver.memory_budget) : p.factor_bytes) + p.state_bytes;

  const std::int64_t interval = config.output.snapshot_interval;
  const double snapshots =
      dynamic && interval > 0 ? std::floor(p.steps / static_cast<double>(interval)) + 1.0 : 0.0;
  p.output_bytes = result_bytes(config, p, snapshots, static_cast<double>(train.dofs()), text_bytes);
  return p;
}

void check_run_limits(const model::Config& config, const RunPrediction& p, const MachineLimits& limits,
                      const KeySources& sources) {
  const auto memory = static_cast<double>(limits.memory_bytes);
  const std::string machine = "this machine has " + format_bytes(memory);
  const bool frontal = config.solver.type == model::SolverType::Frontal;
  if (frontal && static_cast<double>(config.solver.memory_budget) > memory) {
    sources.refuse(config, "solver.memory_budget",
                   "more than the physical memory; " + machine + " (0 keeps the factor in memory)");
  }
  if (p.memory_bytes > memory) {
    std::string need;
    if (p.out_of_core) {
      need =
          "the run's vectors would need " + format_bytes(p.state_bytes) +
          " besides solver.memory_budget = " + format_bytes(static_cast<double>(config.solver.memory_budget));
    } else {
      need = "the in-core factor would need " + format_bytes(p.factor_bytes) + " and the run's vectors " +
             format_bytes(p.state_bytes);
    }
    std::string hint;
    if (!p.out_of_core) {
      hint = frontal
                 ? " (use solver.memory_budget to keep the factor out of core)"
                 : " (use solver.type = frontal with solver.memory_budget to keep the factor out of core)";
    }
    sources.refuse(config, sources.size_key(), need + "; " + machine + hint);
  }
  if (p.out_of_core && p.scratch_bytes > static_cast<double>(limits.scratch_free_bytes)) {
    sources.refuse(config, sources.size_key(),
                   "the out-of-core factor would need " + format_bytes(p.scratch_bytes) + " of scratch in " +
                       limits.scratch_directory + "; it has " +
                       format_bytes(static_cast<double>(limits.scratch_free_bytes)) +
                       " free (set solver.scratch_dir to a larger disk)");
  }
  if (p.output_bytes > static_cast<double>(limits.output_free_bytes)) {
    sources.refuse(config, "output.file",
                   "the result file would need up to " + format_bytes(p.output_bytes) + " (" +
                       std::to_string(static_cast<std::int64_t>(p.steps)) +
                       " steps, output.record_interval = " + std::to_string(config.output.record_interval) +
                       ", output.snapshot_interval = " + std::to_string(config.output.snapshot_interval) +
                       "); " + shown_directory(limits.output_directory) + " has " +
                       format_bytes(static_cast<double>(limits.output_free_bytes)) +
                       " free (raise output.record_interval, or write the file elsewhere)");
  }
}

}  // namespace dati::io
