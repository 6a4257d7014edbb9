// A wheel flat on the full track: `[wheel_defect.N] type = flat` on the leading wheel
// of the ICE2 car; the impact (the peak contact force as the flat passes) grows with speed in the
// low-speed range, as in the lumped model of tests/model_wheel_defects_test.cpp
// (docs/irregularities.md: 120 -> 287 kN from 3.6 to 28.8 km/h for a 50 mm new flat), and the wheel
// unloads where the flat's leading edge (`position`) comes under it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <vector>

#include "model/train.hpp"
#include "model/wheel_defects.hpp"
#include "solver_dynamic_testing.hpp"

namespace dati::solver {
namespace {

using testing::RecordingSink;

struct FlatRun {
  double static_load = 0.0;     ///< P0, N
  double peak = 0.0;            ///< max force of the flat wheel while the flat is under it or just after, N
  double first_unload_x = 0.0;  ///< m, where that wheel's force first falls below 0.98 P0 (the flat's edge)
  double min_force = 1e300;     ///< N, over the run
  double flat_position = 0.0;   ///< m, x of the flat's leading edge under the wheel
};

/// The paper's track and car (docs/input.md defaults), 60 sleepers, time step 2e-5 s; a flat of chord
/// 50 mm (depth 0.68 mm on R = 0.46 m) on wheel 1 with its leading edge under the wheel 0.3 m ahead of
/// the wheel's start, so the run can end 0.3 m after it (one impact; the next is 2 pi R = 2.89 m on).
FlatRun run_flat(model::WheelFlatShape shape, double speed, bool with_flat = true) {
  model::Config config;
  config.track.sleepers = 60;
  config.vehicle.speed = speed;
  config.time.step = 2e-5;
  config.time.duration = 0.01;  // placeholder for train_motion (the start does not depend on it)
  const std::vector<model::Wheel> wheels = model::train_wheels(config.vehicle);
  const double lead = model::train_motion(config, wheels).leading_start;
  model::WheelDefectParams flat;
  flat.name = "wheel_defect.1";
  flat.type = "flat";
  flat.shape = shape == model::WheelFlatShape::New ? "new" : "rounded";
  flat.length = 0.05;
  flat.position = lead + 0.3;
  flat.wheels = {1};
  if (with_flat) config.wheel_defects.push_back(flat);
  config.time.duration = 0.6 / speed;

  const RecordingSink sink = testing::record_run(config);
  FlatRun result;
  result.static_load = sink.layout_.static_wheel_load;
  result.flat_position = flat.position;
  result.first_unload_x = -1.0;
  for (const auto& step : sink.steps) {
    const double x = step.wheel_position[0], f = step.contact_force[0];
    if (result.first_unload_x < 0.0 && f < 0.98 * result.static_load) result.first_unload_x = x;
    result.min_force = std::min(result.min_force, f);
    if (x >= flat.position - 0.01) result.peak = std::max(result.peak, f);
  }
  return result;
}

TEST(WheelFlatOnTheTrack, ImpactGrowsWithSpeedAtLowSpeeds) {
  for (const auto shape : {model::WheelFlatShape::New, model::WheelFlatShape::Rounded}) {
    const char* name = shape == model::WheelFlatShape::New ? "new" : "rounded";
    double previous = 0.0;
    for (const double speed : {1.0, 2.0, 4.0, 8.0}) {  // 3.6 .. 28.8 km/h
      const FlatRun r = run_flat(shape, speed);
      std::printf(
          "[ info ] 50 mm %s flat at %.0f m/s (%.1f km/h): peak %.1f kN (P0 %.1f kN, x %.2f P0), min %.1f "
          "kN, "
          "first below 0.98 P0 %.3f m after the flat's edge\n",
          name, speed, 3.6 * speed, r.peak / 1e3, r.static_load / 1e3, r.peak / r.static_load,
          r.min_force / 1e3, r.first_unload_x - r.flat_position);
      EXPECT_GT(r.peak, previous) << name << " flat, " << speed << " m/s";
      previous = r.peak;
      // The wheel first unloads over the flat: between its leading edge and its end (the rolled
      // distance of the flat, ~ its 50 mm chord), not before.
      EXPECT_GE(r.first_unload_x, r.flat_position) << name << ", " << speed << " m/s";
      EXPECT_LE(r.first_unload_x, r.flat_position + 0.05) << name << ", " << speed << " m/s";
    }
    // At 28.8 km/h the impact is well above the static load (lumped model: 2.9 x P0; a bound of 1.5 x
    // leaves room for the full track's softer, heavier response).
    EXPECT_GT(previous, 1.5 * run_flat(shape, 8.0, false).static_load) << name;
  }
  // Without the flat, the same run stays near the static load (the sleeper-passing variation at
  // 8 m/s is far below 10 %).
  const FlatRun smooth = run_flat(model::WheelFlatShape::New, 8.0, false);
  std::printf("[ info ] no flat at 8 m/s: %.1f .. %.1f kN\n", smooth.min_force / 1e3, smooth.peak / 1e3);
  EXPECT_LT(smooth.peak, 1.1 * smooth.static_load);
  EXPECT_LT(smooth.first_unload_x, 0.0);  // never below 0.98 P0: the unloading above is the flat's
}

}  // namespace
}  // namespace dati::solver
