#pragma once
// The dynamic run (declared in solver/analysis.hpp) with an optional per-phase timing report, and
// the run's conventions for whoever records it:
//  - sink.begin(layout) once; sink.step(record) for the initial state (step 0, t = 0) and after
//    every time step 1 .. layout.steps; sink.snapshot(step, time, field) at step 0 and every
//    config.output.snapshot_interval steps (never for 0); sink.envelopes(...) and sink.end(summary)
//    at the end.
//  - Recorded rail displacements and velocities are total; the rail accelerations are those of the
//    massive part of the state (the wheels' massless rail kinks excluded, docs/dynamics.md section 5).
//  - Wheel defects (config.wheel_defects) enter each wheel's contact compression; hanging sleepers
//    (Track::unilateral_supports) are unilateral unknowns of every step beside the contacts; a
//    hanging probe sleeper's recorded ballast force is its link's force.
//  - On a numerical failure (non-finite state, contact equations not converged) the run calls
//    sink.end with status Failed and the steps done, then throws NumericalFailure (step, time, and
//    the DOF: "rail node 3 deflection (x = 0.825 m)" or "vehicle 0 wheelset 2").
//  - On RunControl::stop_requested the current step is finished and recorded, then the run ends with
//    status Interrupted (envelopes and summary cover the steps done).
//  - start = static: the solver is factorized twice (K for the static state, then the effective
//    stiffness); start = rest: once. With config.solver.window_tolerance > 0 (the default 1e-12)
//    the step is windowed (docs/dynamics.md section 10): each step solves (solver.solve_window) and
//    updates only the DOFs around the train whose state or load is above the tolerance, widened by
//    the measured reach of K^-1; the state outside is exactly zero. The solver is also used between
//    steps for the unit responses of UnitResponseCache (solver/dynamic_system.hpp), so its solves()
//    count exceeds the steps. window_tolerance = 0 is the full step (every DOF, every step).
// Algorithm and equations: docs/dynamics.md.

#include <cstdint>

#include "model/input_rules.hpp"
#include "solver/analysis.hpp"

namespace dati::solver {

/// Wall time of each phase of a dynamic run, s (the per-step phases with RunControl::phase_timings),
/// and contact-solve figures.
struct DynamicTimings {
  double setup_seconds = 0.0;      ///< train, operators, static start, factorization
  double factorize_seconds = 0.0;  ///< the effective stiffness (and K for a static start)
  double rhs_seconds = 0.0;        ///< predictors, M and C products, unit-load columns
  double solve_seconds = 0.0;      ///< the multi-column track solve
  double contact_seconds = 0.0;    ///< vehicle free response, compliance matrix, Newton
  double update_seconds = 0.0;     ///< superposition and Newmark update (track and vehicles)
  double output_seconds = 0.0;     ///< probes, maxima, envelopes, sink.step
  std::int64_t steps = 0;
  std::int64_t contact_iterations = 0;           ///< Newton iterations over the run
  int max_contact_iterations = 0;                ///< in one step
  double max_contact_residual = 0.0;             ///< worst relative residual of the contact equations
  std::int64_t wheel_steps_without_contact = 0;  ///< (wheel, step) pairs with f = 0
  std::int64_t response_fills = 0;       ///< windowed step: rail nodes whose unit responses were solved
  std::int64_t largest_window = 0;       ///< windowed step: DOFs of the largest response window
  std::int64_t window_reach = 0;         ///< windowed step: measured reach of K^-1 (DOFs), the margin
  std::int64_t largest_step_window = 0;  ///< windowed step: DOFs of the largest step window W
  double mean_step_window = 0.0;         ///< windowed step: mean DOFs of W over the steps
};

/// run_dynamic_analysis, filling `timings`.
RunSummary run_dynamic_analysis(const model::Config& config, const model::Track& track, LinearSolver& solver,
                                ResultSink& sink, const RunControl& control, DynamicTimings& timings);
RunSummary run_dynamic_analysis(const RunPlan& plan, LinearSolver& solver, ResultSink& sink,
                                const RunControl& control, DynamicTimings& timings);

}  // namespace dati::solver
