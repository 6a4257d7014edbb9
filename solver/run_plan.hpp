#pragma once
// The run plan: the one place a Config becomes what a run needs, before anything of the run's size
// is allocated or any file is created.
//
//   RunPlan plan(config);                 // track, train, motion, contact law, profiles, integrator, steps
//   RunSummary summary = run_analysis(plan, solver, sink, control);   // solver/analysis.hpp
//
// Building the plan applies every rule of the model that can refuse the input (model::InputError,
// naming the key; io/ maps it to the file and line that set it), so a plan that exists can run.
// The same plan serves the input's validation, `dati run --dry-run`, the run limits' predictions,
// and the static and the dynamic analysis: there is one step count, one layout, one Track.

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "model/contact.hpp"
#include "model/irregularity.hpp"
#include "model/parameters.hpp"
#include "model/track.hpp"
#include "model/train.hpp"
#include "model/vehicle.hpp"
#include "model/wheel_defects.hpp"
#include "solver/linear_solver.hpp"
#include "solver/results.hpp"
#include "solver/time_integrator.hpp"

namespace dati::solver {

class RunPlan {
 public:
  /// The plan of `config` with a Track of its own; pass an rvalue to move a large Config (a
  /// measured profile's table) into the plan instead of copying it.
  explicit RunPlan(model::Config config);
  /// The plan of `config` on `track` (built from the same config), which must outlive the plan.
  RunPlan(const model::Config& config, const model::Track& track);
  RunPlan(const RunPlan&) = delete;
  RunPlan& operator=(const RunPlan&) = delete;

  /// The layout the run announces to its sink (sink.begin): coordinates of every rail node and
  /// sleeper, the wheels, the vehicle DOFs (dynamic runs), the step and the steps.
  RunLayout layout() const;
  bool dynamic() const { return config.analysis.type == model::AnalysisType::Dynamic; }
  /// Snapshots the dynamic run writes (step 0 and every output.snapshot_interval steps); 0 if none.
  std::int64_t snapshots() const;

 private:
  RunPlan(model::Config&& config, const model::Track* given);
  std::unique_ptr<const model::Track> own_track_;  ///< declared first: `track` may refer to it

 public:
  const model::Config config;  ///< the plan's own: it stands alone
  const model::Track& track;
  model::TrainModel train;
  model::TrainMotion motion;  ///< start positions, speed, the automatic duration
  model::ContactLaw law;
  model::IrregularityProfile profile;
  model::WheelDefectProfile wheel_defects;
  double half_patch;                             ///< m, half the contact patch
  std::unique_ptr<TimeIntegrator> integrator;    ///< [time] integrator
  double dt;                                     ///< s
  std::int64_t steps;                            ///< time steps of a dynamic run; 0 for a static one
  std::vector<model::UnilateralSupport> links;   ///< the hanging sleepers' ballast links
  bool half_car;                                 ///< the wheels are contact unknowns
  bool windowed;                                 ///< solver.window_tolerance > 0
  std::size_t wheels, wheel_unknowns, unknowns;  ///< unknowns: the wheels (half cars), then the links
};

/// Analyzes the structure of `track`'s matrices with `solver` (that of K is that of the effective
/// stiffness): the solver's statistics and factor storage then give the factor's predicted size,
/// before any factor exists (`dati run --dry-run`, the run limits' predictions).
void analyze_track(const model::Track& track, LinearSolver& solver);

}  // namespace dati::solver
