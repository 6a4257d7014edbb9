#pragma once
// The layout a run hands to its sink, and the paper's four probes.

#include <array>
#include <cstdint>

#include "model/track.hpp"
#include "model/train.hpp"
#include "model/vehicle.hpp"
#include "solver/dynamics/envelopes.hpp"
#include "solver/results.hpp"

namespace dati::solver {

class RunPlan;

/// The layout of `plan`'s run (RunPlan::layout): a static run records no vehicle states and no steps.
RunLayout make_layout(const RunPlan& plan);

/// The paper's four probes (results.hpp order): rail at mid-bay after the middle sleeper
/// (interpolated), rail over it, the sleeper, its ballast.
std::array<PointProbe, kProbeCount> make_probes(const model::Track& track, const RunLayout& layout);

}  // namespace dati::solver
