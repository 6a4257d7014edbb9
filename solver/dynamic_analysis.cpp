// The dynamic run's entry points (solver/analysis.hpp, solver/dynamic_analysis.hpp): the plan, the
// run (solver/dynamics/dynamic_run.hpp), its steps, its summary. docs/dynamics.md derives the step.
#include "solver/dynamic_analysis.hpp"

#include <sstream>
#include <stdexcept>
#include <vector>

#include "model/contact.hpp"
#include "model/train.hpp"
#include "solver/dynamics/dynamic_run.hpp"
#include "solver/run_plan.hpp"

namespace dati::solver {

double contact_patch_half_length(const model::Config& config, const model::Track& track) {
  const std::vector<model::Wheel> wheels = model::train_wheels(config.vehicle);
  double load = 0.0;
  for (const model::Wheel& wheel : wheels) load += wheel.static_load;
  if (!wheels.empty()) load /= static_cast<double>(wheels.size());
  const double length = model::contact_patch_length(config.contact, load);
  if (length > track.element_length()) {
    std::ostringstream message;
    message << "contact.patch_length = " << length << " m" << (config.contact.patch_length ? "" : " (auto)")
            << " exceeds the rail element length " << track.element_length()
            << " m (track.sleeper_spacing / track.elements_per_bay): use fewer elements per bay or a shorter "
               "contact.patch_length";
    throw std::invalid_argument(message.str());
  }
  return 0.5 * length;
}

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
