#include "solver/run_plan.hpp"

#include <cmath>
#include <utility>

#include "model/input_rules.hpp"
#include "solver/analysis.hpp"
#include "solver/dynamics/run_record.hpp"
#include "solver/track_matrix.hpp"

namespace dati::solver {

RunPlan::RunPlan(model::Config config_) : RunPlan(std::move(config_), nullptr) {}

RunPlan::RunPlan(const model::Config& config_, const model::Track& track_)
    : RunPlan(model::Config(config_), &track_) {}

// The own track is built from the argument before it is moved into `config` (members are
// initialized in declaration order).
RunPlan::RunPlan(model::Config&& config_, const model::Track* given)
    : own_track_(given ? nullptr : std::make_unique<const model::Track>(config_)),
      config(std::move(config_)),
      track(own_track_ ? *own_track_ : *given),
      train(model::make_train(config.vehicle)),
      motion(model::train_motion(config, train.wheels)),
      law(model::make_contact_law(config.contact)),
      profile(model::make_irregularity_profile(config.irregularities)),
      wheel_defects(model::make_wheel_defect_profile(config.wheel_defects, train.wheels.size(),
                                                     config.contact.wheel_radius)),
      half_patch(model::contact_patch_half_length(config, track)),
      integrator(make_time_integrator(config.time)),
      dt(integrator->time_step()),
      steps(dynamic() ? model::time_step_count(config, motion) : 0),
      links(track.unilateral_supports()),
      half_car(train.vehicles > 0),
      windowed(config.solver.window_tolerance > 0.0),
      wheels(train.wheels.size()),
      wheel_unknowns(half_car ? wheels : 0),
      unknowns(wheel_unknowns + links.size()) {
  model::check_irregularities_reach_track(config, profile);
}

RunLayout RunPlan::layout() const {
  return make_layout(*this);
}

std::int64_t RunPlan::snapshots() const {
  const std::int64_t interval = config.output.snapshot_interval;
  return dynamic() && interval > 0 ? steps / interval + 1 : 0;
}

void analyze_track(const model::Track& track, LinearSolver& solver) {
  solver.analyze(TrackMatrixStream(track, 1.0, 0.0, 0.0));
}

RunSummary run_analysis(const RunPlan& plan, LinearSolver& solver, ResultSink& sink,
                        const RunControl& control) {
  return plan.dynamic() ? run_dynamic_analysis(plan, solver, sink, control)
                        : run_static_analysis(plan, solver, sink);
}

}  // namespace dati::solver
