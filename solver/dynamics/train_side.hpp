#pragma once
// The two trains of a dynamic run (solver/dynamics/dynamic_run.hpp's TrainSide): half cars, whose
// wheels are unknowns of every step's contact problem, or moving forces (known constant loads).

#include <memory>

#include "solver/dynamics/dynamic_run.hpp"

namespace dati::solver {

/// The train side of `run`: half cars when its plan has vehicles, moving forces otherwise.
std::unique_ptr<TrainSide> make_train_side(DynamicRun& run);

}  // namespace dati::solver
