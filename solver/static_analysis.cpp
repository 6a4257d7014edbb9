// The static analysis: the train's static wheel loads at their start positions, K u = F.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "model/train.hpp"
#include "solver/analysis.hpp"
#include "solver/track_matrix.hpp"

namespace dati::solver {
namespace {

/// A wheel load standing on the rail: where and how much (N, positive downward).
struct StandingLoad {
  double x = 0.0;
  double load = 0.0;
};

/// Rail deflection at x from the nodal solution u. The loaded element's interior compliance is
/// added for a load standing exactly at x (its exact deflection under its own load); a load
/// elsewhere inside the same element also bends its interior, a term this interpolation does not
/// carry (the probes are nodes for even elements_per_bay, where it vanishes).
double rail_deflection_at(const model::Track& track, const double* u, double x,
                          const std::vector<StandingLoad>& loads) {
  const model::RailPoint point = track.rail_point(x);
  double w = 0.0;
  for (std::size_t k = 0; k < point.dofs.size(); ++k) w += point.weights[k] * u[point.dofs[k]];
  const double same_point = 1e-9 * track.element_length();
  for (const auto& load : loads) {
    if (std::abs(load.x - x) <= same_point) w += point.interior_compliance * load.load;
  }
  return w;
}

}  // namespace

RunSummary run_static_analysis(const model::Config& config, const model::Track& track, LinearSolver& solver,
                               ResultSink& sink) {
  const auto started = std::chrono::steady_clock::now();
  const model::DofMap& dofs = track.dofs();
  const DofIndex n = dofs.size();

  // The train at its start position (train_motion throws TrackTooShort if a wheel is off the track).
  const std::vector<model::Wheel> wheels = model::train_wheels(config.vehicle);
  const model::TrainMotion motion = model::train_motion(config, wheels);
  std::vector<StandingLoad> loads;
  loads.reserve(wheels.size());
  for (const auto& wheel : wheels) loads.push_back({motion.leading_start - wheel.offset, wheel.static_load});

  RunLayout layout;
  layout.analysis = model::AnalysisType::Static;
  layout.dofs = n;
  layout.rail_node_x.resize(static_cast<std::size_t>(dofs.rail_nodes()));
  for (std::int64_t node = 0; node < dofs.rail_nodes(); ++node) {
    layout.rail_node_x[static_cast<std::size_t>(node)] = track.rail_node_x(node);
  }
  layout.sleeper_x.resize(static_cast<std::size_t>(dofs.sleepers()));
  for (std::int64_t i = 0; i < dofs.sleepers(); ++i)
    layout.sleeper_x[static_cast<std::size_t>(i)] = track.sleeper_x(i);
  layout.wheels = static_cast<int>(wheels.size());
  layout.vehicle_dofs = 0;  // a static run records no vehicle states
  layout.probe_sleeper = track.middle_sleeper();
  layout.probe_midspan_x = track.sleeper_x(layout.probe_sleeper) + 0.5 * track.sleeper_spacing();
  double total_load = 0.0;
  for (const auto& load : loads) total_load += load.load;
  layout.static_wheel_load = loads.empty() ? 0.0 : total_load / static_cast<double>(loads.size());
  sink.begin(layout);

  // Consistent nodal loads of each wheel: F[dofs[k]] += weights[k] * P.
  RhsMatrix displacement = RhsMatrix::Zero(n, 1);
  for (const auto& load : loads) {
    const model::RailPoint point = track.rail_point(load.x);
    for (std::size_t k = 0; k < point.dofs.size(); ++k)
      displacement(point.dofs[k], 0) += point.weights[k] * load.load;
  }

  const TrackMatrixStream stiffness(track, 1.0, 0.0, 0.0);
  solver.factorize(stiffness);
  solver.solve(displacement);
  const double* u = displacement.data();  // n x 1, contiguous
  for (DofIndex dof = 0; dof < n; ++dof) {
    if (!std::isfinite(u[dof])) {
      throw NumericalFailure("static solution is not finite at DOF " + std::to_string(dof) + " (" +
                                 dofs.describe(dof, track.sleeper_spacing()) + ")",
                             0, 0.0);
    }
  }

  TrackField field;
  field.rail.resize(static_cast<std::size_t>(dofs.rail_nodes()));
  for (std::int64_t node = 0; node < dofs.rail_nodes(); ++node) {
    field.rail[static_cast<std::size_t>(node)] = u[dofs.rail_deflection(node)];
  }
  field.sleeper.resize(static_cast<std::size_t>(dofs.sleepers()));
  field.ballast.resize(static_cast<std::size_t>(dofs.sleepers()));
  for (std::int64_t i = 0; i < dofs.sleepers(); ++i) {
    field.sleeper[static_cast<std::size_t>(i)] = u[dofs.sleeper(i)];
    field.ballast[static_cast<std::size_t>(i)] = u[dofs.ballast(i)];
  }
  sink.static_field(field);

  // The four probes (shared/INPUT.md) and the forces at the probe sleeper; a static state has no
  // velocity or acceleration.
  const std::int64_t probe = layout.probe_sleeper;
  const std::vector<double> velocity(static_cast<std::size_t>(n), 0.0);
  RunSummary summary;
  summary.status = RunStatus::Completed;
  summary.steps = 0;
  Maxima& maxima = summary.maxima;
  maxima.probe[static_cast<int>(Probe::RailMidspan)].displacement =
      std::abs(rail_deflection_at(track, u, layout.probe_midspan_x, loads));
  maxima.probe[static_cast<int>(Probe::RailSupport)].displacement =
      std::abs(rail_deflection_at(track, u, track.sleeper_x(probe), loads));
  maxima.probe[static_cast<int>(Probe::Sleeper)].displacement = std::abs(u[dofs.sleeper(probe)]);
  maxima.probe[static_cast<int>(Probe::Ballast)].displacement = std::abs(u[dofs.ballast(probe)]);
  maxima.rail_sleeper_force = std::abs(track.pad_force(probe, u, velocity.data()));
  maxima.sleeper_ballast_force = std::abs(track.ballast_force(probe, u, velocity.data()));
  const auto [lightest, heaviest] =
      std::minmax_element(loads.begin(), loads.end(),
                          [](const StandingLoad& a, const StandingLoad& b) { return a.load < b.load; });
  maxima.wheel_rail_force_max = loads.empty() ? 0.0 : heaviest->load;
  maxima.wheel_rail_force_min = loads.empty() ? 0.0 : lightest->load;
  summary.solver = solver.statistics();
  summary.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  sink.end(summary);
  return summary;
}

}  // namespace dati::solver
