#include "io/run_validation.hpp"

#include <stdexcept>
#include <utility>

#include "io/errors.hpp"
#include "model/input_error.hpp"

namespace dati::io {

std::unique_ptr<const solver::RunPlan> plan_run(model::Config config, const KeySources& sources) {
  try {
    return std::make_unique<const solver::RunPlan>(std::move(config));
  } catch (const model::InputError& e) {
    sources.refuse(e);
  } catch (const std::invalid_argument& e) {  // a refusal that names no key: the input as a whole
    sources.refuse(model::InputError("", "", e.what()));
  }
}

std::unique_ptr<const solver::RunPlan> validate_input(const InputSource& source,
                                                      const std::vector<Assignment>& command_line) {
  return plan_run(parse_config(source, command_line), KeySources(source, command_line));
}

}  // namespace dati::io
