#include "solver/dynamics/run_record.hpp"

#include "solver/run_plan.hpp"

namespace dati::solver {

RunLayout make_layout(const RunPlan& plan) {
  const model::Track& track = plan.track;
  const model::TrainModel& train = plan.train;
  const model::DofMap& dofs = track.dofs();
  const bool dynamic = plan.dynamic();
  RunLayout layout;
  layout.analysis = plan.config.analysis.type;
  layout.dofs = dofs.size();
  layout.rail_node_x.resize(static_cast<std::size_t>(dofs.rail_nodes()));
  for (std::int64_t node = 0; node < dofs.rail_nodes(); ++node)
    layout.rail_node_x[static_cast<std::size_t>(node)] = track.rail_node_x(node);
  layout.sleeper_x.resize(static_cast<std::size_t>(dofs.sleepers()));
  for (std::int64_t i = 0; i < dofs.sleepers(); ++i)
    layout.sleeper_x[static_cast<std::size_t>(i)] = track.sleeper_x(i);
  layout.wheels = static_cast<int>(train.wheels.size());
  if (dynamic) {  // a static run records no vehicle states
    layout.vehicle_dofs = train.dofs();
    layout.vehicle_dof_names = train.dof_names();
    layout.time_step = plan.dt;
    layout.steps = plan.steps;
  }
  for (const model::SupportKey key : track.supports().varied_keys()) {
    layout.supports.push_back(
        {model::support_key_name(key), model::support_key_unit(key), track.supports().values(key)});
  }
  layout.probe_sleeper = track.middle_sleeper();
  layout.probe_midspan_x =
      track.sleeper_x(layout.probe_sleeper) + 0.5 * track.bay_length(layout.probe_sleeper);
  double load_sum = 0.0;
  for (const model::Wheel& wheel : train.wheels) load_sum += wheel.static_load;
  layout.static_wheel_load = train.wheels.empty() ? 0.0 : load_sum / static_cast<double>(train.wheels.size());
  return layout;
}

std::array<PointProbe, kProbeCount> make_probes(const model::Track& track, const RunLayout& layout) {
  const model::DofMap& dofs = track.dofs();
  std::array<PointProbe, kProbeCount> probes;
  const model::RailPoint mid = track.rail_point(layout.probe_midspan_x);
  PointProbe& midspan = probes[static_cast<std::size_t>(Probe::RailMidspan)];
  for (std::size_t k = 0; k < 4; ++k) {
    if (mid.weights[k] == 0.0) continue;
    midspan.dofs[static_cast<std::size_t>(midspan.terms)] = mid.dofs[k];
    midspan.weights[static_cast<std::size_t>(midspan.terms)] = mid.weights[k];
    ++midspan.terms;
  }
  probes[static_cast<std::size_t>(Probe::RailSupport)] =
      single_dof_probe(dofs.rail_deflection(dofs.rail_node_of_sleeper(layout.probe_sleeper)));
  probes[static_cast<std::size_t>(Probe::Sleeper)] = single_dof_probe(dofs.sleeper(layout.probe_sleeper));
  probes[static_cast<std::size_t>(Probe::Ballast)] = single_dof_probe(dofs.ballast(layout.probe_sleeper));
  return probes;
}

}  // namespace dati::solver
