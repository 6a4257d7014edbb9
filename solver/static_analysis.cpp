// The static analysis: the train's static wheel loads at their start positions, each spread over its
// contact patch as in the dynamic run, K u = F, with the unilateral ballast links of hanging sleepers
// (springs that act once their gap closes) solved exactly on the factor of K.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "model/train.hpp"
#include "solver/analysis.hpp"
#include "solver/dynamic_system.hpp"
#include "solver/run_plan.hpp"
#include "solver/wall_clock.hpp"

namespace dati::solver {
namespace {

/// A wheel load standing on the rail: where and how much (N, positive downward).
struct StandingLoad {
  double x = 0.0;
  double load = 0.0;
};

/// Rail deflection at x from the nodal solution u: the interpolated nodal value plus the interior
/// deflection of x's element (ends held) under the part of every wheel's contact patch that lies in
/// that element (model::beam_interior_deflection; the point load's own interior compliance for a
/// point load at x, beam_interior_green elsewhere). Exact for statics at any x.
double rail_deflection_at(const model::Track& track, const double* u, double x,
                          const std::vector<StandingLoad>& loads, double half_patch) {
  const model::RailPoint point = track.rail_point(x);
  double w = 0.0;
  for (std::size_t k = 0; k < point.dofs.size(); ++k) w += point.weights[k] * u[point.dofs[k]];
  const double le = track.element_length(point.element);
  const double start = track.rail_node_x(point.element);
  const model::BeamSection& section = track.rail_element_section(point.element);
  const double local = x - start;
  for (const auto& load : loads) {
    if (half_patch == 0.0) {
      if (load.x < start || load.x > start + le) continue;
      w += model::beam_interior_green(section, le, local, load.x - start) * load.load;
      continue;
    }
    const double lo = std::max(0.0, load.x - half_patch), hi = std::min(track.length(), load.x + half_patch);
    const double a1 = std::max(lo, start) - start, a2 = std::min(hi, start + le) - start;
    if (!(a2 > a1)) continue;
    const double share = (a2 - a1) / (hi - lo);
    w += share * model::beam_interior_deflection(section, le, local, a1, a2) * load.load;
  }
  return w;
}

}  // namespace

RunSummary run_static_analysis(const model::Config& config, const model::Track& track, LinearSolver& solver,
                               ResultSink& sink) {
  const RunPlan plan(config, track);
  return run_static_analysis(plan, solver, sink);
}

RunSummary run_static_analysis(const RunPlan& plan, LinearSolver& solver, ResultSink& sink) {
  const auto started = std::chrono::steady_clock::now();
  const model::Track& track = plan.track;
  const model::DofMap& dofs = track.dofs();
  const DofIndex n = dofs.size();

  // The train at its start position.
  std::vector<StandingLoad> loads;
  loads.reserve(plan.wheels);
  for (const auto& wheel : plan.train.wheels)
    loads.push_back({plan.motion.leading_start - wheel.offset, wheel.static_load});

  const RunLayout layout = plan.layout();
  sink.begin(layout);

  // Each wheel's load over its contact patch (consistent nodal loads), the links' forces by the
  // active set on the factor of K (solver/dynamic_system.hpp).
  const double half_patch = plan.half_patch;
  std::vector<model::RailPatch> patches;
  std::vector<double> wheel_loads;
  for (const auto& load : loads) {
    patches.push_back(track.rail_patch(load.x, half_patch));
    wheel_loads.push_back(load.load);
  }
  const StaticTrackState state = static_track_state(track, solver, patches, wheel_loads, plan.links);
  const double* u = state.displacement.data();
  for (DofIndex dof = 0; dof < n; ++dof) {
    if (!std::isfinite(u[dof])) {
      throw NumericalFailure(
          "static solution is not finite at DOF " + std::to_string(dof) + " (" + track.describe(dof) + ")", 0,
          0.0);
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

  // The four probes (docs/conventions.md) and the forces at the probe sleeper; a static state has no
  // velocity or acceleration.
  const std::int64_t probe = layout.probe_sleeper;
  const std::vector<double> velocity(static_cast<std::size_t>(n), 0.0);
  RunSummary summary;
  summary.status = RunStatus::Completed;
  summary.steps = 0;
  Maxima& maxima = summary.maxima;
  maxima.probe[static_cast<int>(Probe::RailMidspan)].displacement =
      std::abs(rail_deflection_at(track, u, layout.probe_midspan_x, loads, half_patch));
  maxima.probe[static_cast<int>(Probe::RailSupport)].displacement =
      std::abs(rail_deflection_at(track, u, track.sleeper_x(probe), loads, half_patch));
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
  summary.wall_seconds = seconds_since(started);
  sink.end(summary);
  return summary;
}

}  // namespace dati::solver
