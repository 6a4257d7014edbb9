#pragma once
// The two ways of solving the track half of a step (solver/dynamics/dynamic_run.hpp's TrackSolve):
//  - FullTrackSolve (solver.window_tolerance = 0): every DOF every step, one multi-column solve
//    [free | a unit load per unknown];
//  - WindowedTrackSolve (> 0, docs/dynamics.md section 10): the free column alone on the active
//    window W, the unknowns' unit responses from UnitResponseCache.

#include <memory>

#include "solver/dynamics/dynamic_run.hpp"

namespace dati::solver {

/// The track solve of `run` (solver.window_tolerance of its plan): full or windowed. `responses`
/// (windowed runs with unknowns) and `envelopes` must outlive it.
std::unique_ptr<TrackSolve> make_track_solve(DynamicRun& run, UnitResponseCache* responses,
                                             EnvelopeTracker& envelopes, WindowSummary& summary,
                                             DofIndex reach);

}  // namespace dati::solver
