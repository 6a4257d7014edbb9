// A hanging (unsupported) sleeper in a dynamic run: `[defect.N] type =
// hanging-sleeper` with a gap between the sleeper and the ballast. The sleeper carries no ballast
// force until the gap closes; then it carries less than an intact sleeper does, and its neighbours
// carry more. (A sleeper left hanging freely, the link never acting, would fail the first test: the
// law's force K_b times its large opening exceeds the intact force.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "solver_dynamic_testing.hpp"

namespace dati::solver {
namespace {

using testing::RecordingSink;

constexpr int kSleeper = static_cast<int>(Probe::Sleeper);
constexpr int kBallast = static_cast<int>(Probe::Ballast);
constexpr double kGap = 0.2e-3;  // m; an intact sleeper moves 0.5 mm on its ballast under the wheel

/// The compact car on 40 sleepers (tests/solver_dynamic_testing.hpp), time step 5e-5 s; a hanging
/// sleeper at `sleeper` (none for -1). The probes (and the recorded pad and ballast forces) are those
/// of the middle sleeper, 19.
RecordingSink run(std::int64_t sleeper) {
  model::Config config = testing::compact_config(40);
  config.time.step = 5e-5;
  if (sleeper >= 0) testing::add_hanging_sleeper(config, sleeper, kGap);
  return testing::record_run(config);
}

TEST(HangingSleeperOnTheTrack, CarriesNoForceUntilTheGapClosesAndLessThanIntact) {
  const RecordingSink intact = run(-1);
  const std::int64_t middle = intact.layout_.probe_sleeper;
  const RecordingSink hanging = run(middle);
  ASSERT_EQ(hanging.steps.size(), intact.steps.size());
  double max_force = 0.0, max_opening = -1.0;
  int closed_steps = 0;
  for (const auto& s : hanging.steps) {
    // Opening beyond the gap: z_s - z_b - gap (m), from the probes of that sleeper and its ballast.
    const double opening = s.probe[kSleeper].displacement - s.probe[kBallast].displacement - kGap;
    max_opening = std::max(max_opening, opening);
    if (opening < 0.0) {
      EXPECT_EQ(s.ballast_force, 0.0) << "step " << s.step << ": the gap is open by " << -opening << " m";
    } else {
      ++closed_steps;
    }
    max_force = std::max(max_force, s.ballast_force);
  }
  double intact_force = 0.0;
  for (const auto& s : intact.steps) intact_force = std::max(intact_force, s.ballast_force);
  std::printf(
      "[ info ] gap %.2f mm: closed during %d of %zu steps, max opening beyond the gap %.3f mm; "
      "ballast force max %.1f kN (intact %.1f kN)\n",
      1e3 * kGap, closed_steps, hanging.steps.size(), 1e3 * max_opening, max_force / 1e3, intact_force / 1e3);
  EXPECT_GT(closed_steps, 0) << "the gap must close under the wheels for this test to mean anything";
  EXPECT_GT(max_force, 0.0);
  // With the gap, the sleeper takes part of its intact share only: the link's force stays below the
  // intact sleeper's. (A sleeper left hanging freely would report K_b times an opening of ~1 mm, more
  // than the intact force.)
  EXPECT_LT(max_force, intact_force);
}

TEST(HangingSleeperOnTheTrack, NeighboursCarryMore) {
  const RecordingSink intact = run(-1);
  const std::int64_t middle = intact.layout_.probe_sleeper;
  const RecordingSink next_hanging = run(middle + 1);  // the probe sleeper is its neighbour
  double intact_pad = 0.0, intact_ballast = 0.0, pad = 0.0, ballast = 0.0;
  for (const auto& s : intact.steps) {
    intact_pad = std::max(intact_pad, s.pad_force);
    intact_ballast = std::max(intact_ballast, s.ballast_force);
  }
  for (const auto& s : next_hanging.steps) {
    pad = std::max(pad, s.pad_force);
    ballast = std::max(ballast, s.ballast_force);
  }
  std::printf(
      "[ info ] neighbour of a hanging sleeper: pad force max %.1f kN (intact %.1f), ballast %.1f kN "
      "(intact %.1f)\n",
      pad / 1e3, intact_pad / 1e3, ballast / 1e3, intact_ballast / 1e3);
  EXPECT_GT(pad, intact_pad);
  EXPECT_GT(ballast, intact_ballast);
}

}  // namespace
}  // namespace dati::solver
