#include "io/run_validation.hpp"

#include <stdexcept>

#include "io/errors.hpp"
#include "model/input_error.hpp"

namespace dati::io {

std::unique_ptr<const solver::RunPlan> plan_run(const model::Config& config, const KeySources& sources) {
  try {
    return std::make_unique<const solver::RunPlan>(config);
  } catch (const model::InputError& e) {
    sources.refuse(e);
  } catch (const std::invalid_argument& e) {  // a model refusal not yet typed: the input as a whole
    sources.refuse(model::InputError("", "", e.what()));
  }
}

ValidInput validate_input(const InputSource& source, const std::vector<Assignment>& command_line) {
  ValidInput valid;
  valid.config = parse_config(source, command_line);
  valid.plan = plan_run(valid.config, KeySources(source, command_line));
  return valid;
}

}  // namespace dati::io
