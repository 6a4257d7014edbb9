#pragma once
// The two analyses a run can do, each reading like the algorithm: set up, factorize once, (step),
// hand results to a ResultSink as they are produced.

#include <atomic>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>

#include "model/parameters.hpp"
#include "model/track.hpp"
#include "solver/linear_solver.hpp"
#include "solver/results.hpp"

namespace dati::solver {

/// A state that is not finite, or a contact solve that does not converge: names step, time and DOF.
class NumericalFailure : public std::runtime_error {
 public:
  NumericalFailure(const std::string& what, std::int64_t step, double time)
      : std::runtime_error(what), step_(step), time_(time) {}
  std::int64_t step() const { return step_; }
  double time() const { return time_; }

 private:
  std::int64_t step_;
  double time_;
};

class SupportForcePeaks;  // solver/dynamics/support_peaks.hpp

/// How a caller steers a long run.
struct RunControl {
  /// Set (e.g. by a signal handler) to stop after the current step with status Interrupted.
  const std::atomic<bool>* stop_requested = nullptr;
  /// Called after each step (step done, steps planned); keep it cheap.
  std::function<void(std::int64_t, std::int64_t)> progress;
  /// Dynamic runs: when set, every step's support forces update it (its track must be the run's).
  SupportForcePeaks* support_peaks = nullptr;
  /// Dynamic runs: time each phase of every step (DynamicTimings::rhs_seconds ... output_seconds),
  /// five clock reads a step; off, those stay zero.
  bool phase_timings = false;
};

class RunPlan;  // solver/run_plan.hpp

/// The analysis `plan` asks for (config.analysis.type), run with `solver` (built from
/// plan.config.solver): run_static_analysis or run_dynamic_analysis.
RunSummary run_analysis(const RunPlan& plan, LinearSolver& solver, ResultSink& sink,
                        const RunControl& control = {});
RunSummary run_static_analysis(const RunPlan& plan, LinearSolver& solver, ResultSink& sink);
RunSummary run_dynamic_analysis(const RunPlan& plan, LinearSolver& solver, ResultSink& sink,
                                const RunControl& control = {});

/// Static analysis: the train's static wheel loads at their start positions on the track,
/// K u = F, solved with `solver`. Hands layout, the deflected track (static_field) and the summary to
/// `sink`; returns the summary.
RunSummary run_static_analysis(const model::Config& config, const model::Track& track, LinearSolver& solver,
                               ResultSink& sink);

/// Dynamic analysis: the train running over the track, Newmark (or generalized-alpha) in time, exact
/// non-linear contact per step, the track's effective stiffness factorized once.
RunSummary run_dynamic_analysis(const model::Config& config, const model::Track& track, LinearSolver& solver,
                                ResultSink& sink, const RunControl& control = {});

}  // namespace dati::solver
