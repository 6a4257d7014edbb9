#pragma once
// The frontal solver's public header: FrontalSolver and FrontalOptions live in
// solver/linear/frontal/frontal_solver.hpp, beside the layers they compose.

#include "solver/linear/frontal/frontal_solver.hpp"
