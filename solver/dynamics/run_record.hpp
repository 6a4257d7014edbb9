#pragma once
// The layout a dynamic run hands to its sink, and the paper's four probes.

#include <array>
#include <cstdint>

#include "model/track.hpp"
#include "model/train.hpp"
#include "model/vehicle.hpp"
#include "solver/dynamics/envelopes.hpp"
#include "solver/results.hpp"

namespace dati::solver {

RunLayout make_layout(const model::Track& track, const model::TrainModel& train, double dt,
                      std::int64_t steps);

/// The paper's four probes (results.hpp order): rail at mid-bay after the middle sleeper
/// (interpolated), rail over it, the sleeper, its ballast.
std::array<PointProbe, kProbeCount> make_probes(const model::Track& track, const RunLayout& layout);

}  // namespace dati::solver
