// Dynamic runs on a track whose support varies along the line ([zone.N], [field.N];
// model/support_profile.hpp): a zone over the whole track is the uniform track with its values,
// the three linear solvers agree, the out-of-core frontal factor gives the in-core run bit for bit,
// and the windowed step keeps the full step's results.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <memory>
#include <vector>

#include "solver/dynamic_analysis.hpp"
#include "solver/linear_solver.hpp"
#include "solver_dynamic_testing.hpp"

namespace dati::solver {
namespace {

using testing::RecordingSink;

constexpr int kRailSupport = static_cast<int>(Probe::RailSupport);

/// The compact car over 40 sleepers for 0.03 s, with a soft zone (ramp in and out) and a lognormal
/// field on the ballast stiffness; `spaced`: also sleepers laid closer (0.4 m instead of 0.55 m) from
/// x = 6 m on, reached over a 0.8 m ramp, which the leading wheel crosses.
model::Config transition_config(bool spaced = false) {
  model::Config config = testing::compact_config(40);
  config.time.duration = 0.03;
  model::ZoneParams zone;
  zone.name = "zone.1";
  zone.start = 3.0;  // under the car, whose leading wheel starts at 5.6 m and runs 1.3 m
  zone.end = 9.0;
  zone.ramp_in = 1.0;
  zone.ramp_out = 0.5;
  zone.values = {{model::SupportKey::PadStiffness, 60e6}, {model::SupportKey::FormationStiffness, 40e6}};
  config.zones.push_back(zone);
  model::SupportFieldParams field;
  field.name = "field.1";
  field.key = model::SupportKey::BallastStiffness;
  field.cov = 0.3;
  field.correlation_length = 2.0;
  field.seed = 11;
  config.fields.push_back(field);
  if (spaced) {
    model::ZoneParams dense;
    dense.name = "zone.2";
    dense.start = 6.0;
    dense.end = 12.0;
    dense.ramp_in = 0.8;
    dense.values = {{model::SupportKey::SleeperSpacing, 0.4}};
    config.zones.push_back(dense);
  }
  return config;
}

RecordingSink run_with(const model::Config& config, const model::SolverParams& params) {
  const model::Track track(config);
  const std::unique_ptr<LinearSolver> solver = make_linear_solver(params);
  RecordingSink sink;
  run_dynamic_analysis(config, track, *solver, sink);
  return sink;
}

double largest_probe_difference(const RecordingSink& a, const RecordingSink& b) {
  double largest = 0.0;
  for (std::size_t s = 0; s < a.steps.size(); ++s) {
    for (int probe = 0; probe < kProbeCount; ++probe)
      largest = std::max(
          largest, std::abs(a.steps[s].probe[probe].displacement - b.steps[s].probe[probe].displacement));
    largest = std::max(largest,
                       testing::max_difference(a.steps[s].contact_force, b.steps[s].contact_force) * 1e-12);
  }
  return largest;
}

/// Over the steps of two runs of the same length: the largest rail deflection over the support of
/// b, and the largest differences of the wheel-rail forces and of the probes' displacements.
struct HistoryDifferences {
  double max_u = 0.0, force = 0.0, rail = 0.0;
};
HistoryDifferences history_differences(const RecordingSink& a, const RecordingSink& b) {
  HistoryDifferences d;
  for (std::size_t s = 0; s < a.steps.size(); ++s) {
    d.max_u = std::max(d.max_u, std::abs(b.steps[s].probe[kRailSupport].displacement));
    d.force = std::max(d.force, testing::max_difference(a.steps[s].contact_force, b.steps[s].contact_force));
    for (int probe = 0; probe < kProbeCount; ++probe)
      d.rail = std::max(
          d.rail, std::abs(a.steps[s].probe[probe].displacement - b.steps[s].probe[probe].displacement));
  }
  return d;
}

// The zone's values on every sleeper give the uniform track's matrices in the same sums (but a
// varying support's elements are built per sleeper): the histories agree to 1e-12 relative.
TEST(VaryingTrackRun, AZoneOverTheWholeTrackRunsAsTheUniformTrackWithItsValues) {
  model::Config zoned = testing::compact_config(40);
  zoned.time.duration = 0.02;
  model::ZoneParams zone;
  zone.name = "zone.1";
  zone.start = 0.0;
  zone.end = 39 * zoned.track.sleeper_spacing;
  zone.values = {{model::SupportKey::PadStiffness, 500e6},
                 {model::SupportKey::BallastStiffness, 120e6},
                 {model::SupportKey::SleeperMass, 250.0},
                 {model::SupportKey::FormationDamping, 90e3}};
  zoned.zones.push_back(zone);
  model::Config uniform = testing::compact_config(40);
  uniform.time.duration = 0.02;
  uniform.pad.stiffness = 500e6;
  uniform.ballast.stiffness = 120e6;
  uniform.sleeper.mass = 250.0;
  uniform.formation.damping = 90e3;
  model::SolverParams frontal;
  const RecordingSink a = run_with(zoned, frontal), b = run_with(uniform, frontal);
  ASSERT_EQ(a.steps.size(), b.steps.size());
  const auto [max_u, force, rail] = history_differences(a, b);
  EXPECT_LE(force, 1e-12 * b.layout_.static_wheel_load);
  EXPECT_LE(rail, 1e-12 * max_u);
  // The profile is in the layout; the uniform track has none.
  ASSERT_EQ(a.layout_.supports.size(), 4u);
  EXPECT_EQ(a.layout_.supports[0].key, "pad.stiffness");
  EXPECT_EQ(a.layout_.supports[0].unit, "N/m");
  EXPECT_EQ(a.layout_.supports[0].values.size(), 40u);
  EXPECT_TRUE(b.layout_.supports.empty());
}

/// Band, CHOLMOD and frontal on `config`: round-off apart.
void solvers_agree_on(const model::Config& config) {
  model::SolverParams band, cholmod, frontal;
  band.type = model::SolverType::Band;
  cholmod.type = model::SolverType::Cholmod;
  const RecordingSink a = run_with(config, band), b = run_with(config, cholmod),
                      c = run_with(config, frontal);
  double max_u = 0.0;
  for (const auto& s : a.steps) max_u = std::max(max_u, std::abs(s.probe[kRailSupport].displacement));
  ASSERT_GT(max_u, 0.0);
  EXPECT_LE(largest_probe_difference(a, b), 1e-9 * max_u);
  EXPECT_LE(largest_probe_difference(a, c), 1e-9 * max_u);
  // The transition shows: the car on the soft zone deflects the rail more than on the uniform track.
  model::Config uniform = testing::compact_config(40);
  uniform.time.duration = config.time.duration;
  uniform.zones.clear();
  uniform.fields.clear();
  const RecordingSink d = run_with(uniform, band);
  const auto largest = [](const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); };
  EXPECT_GT(largest(a.envelopes_.max.rail), 1.5 * largest(d.envelopes_.max.rail));
}

// Band, CHOLMOD and frontal on the transition, with and without a change of sleeper spacing:
// round-off apart (1e-9 relative, as for a uniform track).
TEST(VaryingTrackRun, BandCholmodAndFrontalAgreeOnATransition) {
  for (const bool spaced : {false, true}) {
    SCOPED_TRACE(spaced ? "spaced" : "uniformly spaced");
    solvers_agree_on(transition_config(spaced));
  }
}

// Refining the rail mesh converges the envelope of a transition (with sleepers laid closer over a
// ramp, so that bays of every length are refined): the largest difference of the rail deflection
// envelope over the sleepers' nodes against 8 elements per bay falls with each halving of the
// element (1, 2, 4 elements per bay).
TEST(VaryingTrackRun, RefiningTheMeshConvergesTheEnvelope) {
  model::SolverParams band;
  band.type = model::SolverType::Band;
  const auto envelope_over_sleepers = [&](int per_bay) {
    model::Config config = transition_config(true);
    config.track.elements_per_bay = per_bay;
    const RecordingSink run = run_with(config, band);
    std::vector<double> over_sleepers;
    for (std::size_t i = 0; i < 40; ++i)
      over_sleepers.push_back(run.envelopes_.max.rail[i * static_cast<std::size_t>(per_bay)]);
    return over_sleepers;
  };
  const std::vector<double> finest = envelope_over_sleepers(8);
  const double peak = *std::max_element(finest.begin(), finest.end());
  double previous = 0.0;
  for (const int per_bay : {1, 2, 4}) {
    const double difference = testing::max_difference(envelope_over_sleepers(per_bay), finest);
    std::cout << per_bay << " elements per bay: " << difference / peak << " of the peak\n";
    if (per_bay > 1) {
      EXPECT_LT(difference, previous) << per_bay << " elements per bay";
    }
    previous = difference;
  }
  EXPECT_LT(previous, 1e-4 * peak);  // 4 elements per bay: 4e-5 of the peak from the 8-element envelope
}

// The out-of-core frontal factor of a transition (sleepers laid closer too) gives the in-core run
// bit for bit.
TEST(VaryingTrackRun, OutOfCoreFrontalIsBitwiseTheInCoreRun) {
  const model::Config config = transition_config(true);
  const std::filesystem::path scratch =
      std::filesystem::temp_directory_path() / ("dati-varying-ooc-" + std::to_string(::getpid()));
  std::filesystem::create_directories(scratch);
  model::SolverParams in_core, on_disk;
  on_disk.memory_budget = 16384;
  on_disk.scratch_dir = scratch.string();
  const RecordingSink a = run_with(config, in_core), b = run_with(config, on_disk);
  std::filesystem::remove_all(scratch);
  EXPECT_GT(b.summary_.solver.scratch_bytes_written, 0u);
  ASSERT_EQ(a.steps.size(), b.steps.size());
  for (std::size_t s = 0; s < a.steps.size(); ++s) {
    ASSERT_EQ(std::memcmp(a.steps[s].contact_force.data(), b.steps[s].contact_force.data(),
                          sizeof(double) * a.steps[s].contact_force.size()),
              0)
        << "step " << s;
    for (int probe = 0; probe < kProbeCount; ++probe)
      ASSERT_EQ(a.steps[s].probe[probe].displacement, b.steps[s].probe[probe].displacement) << "step " << s;
  }
}

// A zone over the whole track that lays the sleepers at 0.45 m runs as the uniform track at 0.45 m.
// Each bay's rail element is the uniform track's (its length is the spacing, exactly), but the
// positions are sums of the spacing, not i * spacing: at 17 m a position differs by its rounding
// (2e-15 m), which moves where each wheel's contact point falls in its element, and the contact's
// stiff Hertz spring amplifies that: the histories agree to 1e-10 relative (measured 5.4e-12 for
// the force, 5.5e-13 for the rail).
TEST(VaryingTrackRun, AWholeTrackSpacingZoneRunsAsTheUniformTrackAtThatSpacing) {
  model::Config zoned = testing::compact_config(40);
  zoned.time.duration = 0.02;
  zoned.track.elements_per_bay = 2;
  model::ZoneParams zone;
  zone.name = "zone.1";
  zone.start = 0.0;
  zone.end = 100.0;
  zone.values = {{model::SupportKey::SleeperSpacing, 0.45}};
  zoned.zones.push_back(zone);
  zoned.vehicle.start_position = 6.0;
  model::Config uniform = zoned;
  uniform.zones.clear();
  uniform.track.sleeper_spacing = 0.45;
  model::SolverParams frontal;
  const RecordingSink a = run_with(zoned, frontal), b = run_with(uniform, frontal);
  ASSERT_EQ(a.steps.size(), b.steps.size());
  const auto [max_u, force, rail] = history_differences(a, b);
  ASSERT_GT(max_u, 0.0);
  EXPECT_LE(force, 1e-10 * b.layout_.static_wheel_load);
  EXPECT_LE(rail, 1e-10 * max_u);
  EXPECT_NEAR(a.layout_.sleeper_x.back(), 39 * 0.45, 1e-12);
}

}  // namespace
}  // namespace dati::solver
