#pragma once
// The input's validation as a run sees it: the keys one by one and the checks that need only the
// input (io/config.hpp, parse_config), then the run plan (solver/run_plan.hpp), whose construction
// applies every rule of the model (model/input_rules.hpp and the model's constructors). A refusal
// of the model (model::InputError) becomes the same one-line ConfigError as a refused key:
//   <file>:<line>: <section.key> = <value as written>: <what is allowed>
// (the input's name and the value in force when the key was not given).

#include <memory>
#include <vector>

#include "io/config.hpp"
#include "solver/run_plan.hpp"

namespace dati::io {

/// The plan of `config` (which parse_config accepted; moved into the plan, whose `config` it then
/// is), refusals named through `sources`.
std::unique_ptr<const solver::RunPlan> plan_run(model::Config config, const KeySources& sources);

/// parse_config, then plan_run: the plan of a valid input (its configuration: plan->config).
std::unique_ptr<const solver::RunPlan> validate_input(const InputSource& source,
                                                      const std::vector<Assignment>& command_line = {});

}  // namespace dati::io
