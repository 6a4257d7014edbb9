// The dynamic run's entry points (solver/analysis.hpp, solver/dynamic_analysis.hpp): the plan, the
// run (solver/dynamics/dynamic_run.hpp), its steps, its summary. docs/dynamics.md derives the step.
#include "solver/dynamic_analysis.hpp"

#include "solver/dynamics/dynamic_run.hpp"
#include "solver/run_plan.hpp"

namespace dati::solver {

RunSummary run_dynamic_analysis(const model::Config& config, const model::Track& track, LinearSolver& solver,
                                ResultSink& sink, const RunControl& control) {
  DynamicTimings timings;
  return run_dynamic_analysis(config, track, solver, sink, control, timings);
}

RunSummary run_dynamic_analysis(const model::Config& config, const model::Track& track, LinearSolver& solver,
                                ResultSink& sink, const RunControl& control, DynamicTimings& timings) {
  const RunPlan plan(config, track);
  return run_dynamic_analysis(plan, solver, sink, control, timings);
}

RunSummary run_dynamic_analysis(const RunPlan& plan, LinearSolver& solver, ResultSink& sink,
                                const RunControl& control) {
  DynamicTimings timings;
  return run_dynamic_analysis(plan, solver, sink, control, timings);
}

RunSummary run_dynamic_analysis(const RunPlan& plan, LinearSolver& solver, ResultSink& sink,
                                const RunControl& control, DynamicTimings& timings) {
  timings = DynamicTimings{};
  DynamicRun run(plan, solver, sink, control, timings);
  run.start();
  while (run.step()) {
  }
  return run.finish();
}

}  // namespace dati::solver
