// A track whose support varies along the line (model/support_profile.hpp, [zone.N], [field.N]):
// the elements take each sleeper's own values, a zone over the whole track is the uniform track
// with the zone's values, statics far from a transition approach Hetényi's value for the local
// foundation, a ramp of vanishing length converges to the step, and the semi-infinite ends take
// the support at each end.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <string>

#include "model/input_error.hpp"
#include "model/track.hpp"
#include "tests/model_testing.hpp"

namespace dati::model {
namespace {

using testing::assemble;
using testing::solve_static;
using testing::winkler_config;

constexpr double kLoad = 100e3;  // N

/// Every one of the ten support keys of `config` scaled by `factor`, as a zone over [start, end].
ZoneParams scaled_zone(const Config& config, double start, double end, double factor) {
  ZoneParams zone;
  zone.name = "zone.1";
  zone.start = start;
  zone.end = end;
  for (int k = 0; k < kSupportKeyCount; ++k) {
    const auto key = static_cast<SupportKey>(k);
    if (key == SupportKey::SleeperSpacing) continue;
    const double value = uniform_support_value(config, key);
    zone.values.emplace_back(key, (value > 0.0 ? value : 1e5) * factor);
  }
  return zone;
}

/// The uniform config with the zone's values.
Config with_values(Config config, const ZoneParams& zone) {
  for (const auto& [key, value] : zone.values) {
    switch (key) {
      case SupportKey::PadStiffness:
        config.pad.stiffness = value;
        break;
      case SupportKey::PadDamping:
        config.pad.damping = value;
        break;
      case SupportKey::SleeperMass:
        config.sleeper.mass = value;
        break;
      case SupportKey::BallastMass:
        config.ballast.mass = value;
        break;
      case SupportKey::BallastStiffness:
        config.ballast.stiffness = value;
        break;
      case SupportKey::BallastDamping:
        config.ballast.damping = value;
        break;
      case SupportKey::BallastShearStiffness:
        config.ballast.shear_stiffness = value;
        break;
      case SupportKey::BallastShearDamping:
        config.ballast.shear_damping = value;
        break;
      case SupportKey::FormationStiffness:
        config.formation.stiffness = value;
        break;
      case SupportKey::FormationDamping:
        config.formation.damping = value;
        break;
      case SupportKey::SleeperSpacing:
        config.track.sleeper_spacing = value;
        break;
    }
  }
  return config;
}

double max_relative_difference(const Eigen::SparseMatrix<double>& a, const Eigen::SparseMatrix<double>& b) {
  const Eigen::MatrixXd da(a), db(b);
  return (da - db).cwiseAbs().maxCoeff() / db.cwiseAbs().maxCoeff();
}

TEST(VaryingTrack, AZoneOverTheWholeTrackIsTheUniformTrackWithItsValues) {
  Config base;
  base.track.sleepers = 30;
  const double length = 29 * base.track.sleeper_spacing;
  for (const SleeperModel sleeper : {SleeperModel::Rigid, SleeperModel::Beam}) {
    base.sleeper.model = sleeper;
    Config zoned = base;
    const ZoneParams zone = scaled_zone(base, 0.0, length, 1.7);
    zoned.zones.push_back(zone);
    if (sleeper == SleeperModel::Beam) {  // the beam sleeper does not read sleeper.mass
      std::erase_if(zoned.zones[0].values, [](const auto& v) { return v.first == SupportKey::SleeperMass; });
    }
    const Config uniform = with_values(base, zoned.zones[0]);
    const Track a(zoned), b(uniform);
    ASSERT_FALSE(a.supports().uniform());
    ASSERT_TRUE(b.supports().uniform());
    const auto sa = assemble(a), sb = assemble(b);
    // The same sums in the same order, except the beam sleeper's foundation, scaled by a ratio.
    EXPECT_LE(max_relative_difference(sa.K, sb.K), 1e-12);
    EXPECT_LE(max_relative_difference(sa.C, sb.C), 1e-12);
    EXPECT_LE(max_relative_difference(sa.M, sb.M), 1e-12);
    // The ends take the end sleepers' support: the same end elements.
    for (const EndSide side : {EndSide::Left, EndSide::Right}) {
      EXPECT_NEAR(a.end_beam(side).foundation_modulus, b.end_beam(side).foundation_modulus,
                  1e-12 * b.end_beam(side).foundation_modulus);
      EXPECT_NEAR(a.end_beam(side).mass_per_length, b.end_beam(side).mass_per_length,
                  1e-12 * b.end_beam(side).mass_per_length);
    }
    for (std::int64_t i = 0; i < 30; ++i) {
      EXPECT_NEAR(a.pad_stiffness(i), b.pad_stiffness(i), 1e-12 * b.pad_stiffness(i));
      EXPECT_NEAR(a.pad_damping(i), b.pad_damping(i), 1e-12 * b.pad_damping(i));
    }
  }
}

TEST(VaryingTrack, EachSupportTakesItsSleepersValuesAndTheDefectsActOnThem) {
  Config config;
  config.track.sleepers = 20;
  ZoneParams zone;
  zone.name = "zone.1";
  zone.start = 2.0;
  zone.end = 4.0;
  zone.values = {{SupportKey::PadStiffness, 960e6}, {SupportKey::FormationStiffness, 520e6}};
  config.zones.push_back(zone);
  TrackDefectParams fastening;
  fastening.name = "defect.1";
  fastening.type = TrackDefectType::Fastening;
  fastening.sleeper = 5;  // x = 2.75 m, in the zone
  fastening.stiffness_factor = 0.25;
  config.defects.push_back(fastening);
  const Track track(config);
  const auto system = assemble(track);
  for (std::int64_t i = 0; i < 20; ++i) {
    const double x = track.sleeper_x(i);
    const bool inside = x >= 2.0 && x <= 4.0;
    const double pad = (inside ? 960e6 : 240e6) * (i == 5 ? 0.25 : 1.0);
    EXPECT_DOUBLE_EQ(track.pad_stiffness(i), pad) << "sleeper " << i;
    // The formation spring is the ballast DOF's diagonal less the ballast link.
    const auto b = static_cast<Eigen::Index>(track.dofs().ballast(i));
    EXPECT_NEAR(system.K.coeff(b, b), 70e6 + (inside ? 520e6 : 130e6), 1e-6) << "sleeper " << i;
  }
}

/// Statics under kLoad at rail node `node`.
Eigen::VectorXd node_load_deflection(const Track& track, std::int64_t node) {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(track.dofs().size()));
  f(track.dofs().rail_deflection(node)) = kLoad;
  return solve_static(track, f);
}

// A long soft zone and a long stiff zone (the foundation four times stiffer past x = 40 m): 20 m from
// the transition, each approaches Hetényi's w(0) = P beta / 2k for its own foundation, beta =
// (k / 4 EI)^(1/4). The lumping of the foundation at a = 0.05 m costs O((beta a)^4): 6.8e-8 relative
// on the soft side (beta a = 0.056, tests/model_track_test.cpp), (1.41)^4 = 4x that on the stiff
// side (beta a = 0.079); the transition 20 m away (22 / beta soft, 32 / beta stiff) adds e^-22 and
// less. Bounds: 2e-7 (as the uniform Hetényi test) and 8e-7.
TEST(VaryingTrack, FarFromATransitionEachSideApproachesHetenyiForItsOwnFoundation) {
  const double k_soft = 40e6, a = 0.05;
  Config config = winkler_config(k_soft, a, 1601, BeamTheory::EulerBernoulli);  // 80 m
  ZoneParams stiff;
  stiff.name = "zone.1";
  stiff.start = 40.0;
  stiff.end = 80.0;
  for (const SupportKey key :
       {SupportKey::PadStiffness, SupportKey::BallastStiffness, SupportKey::FormationStiffness})
    stiff.values.emplace_back(key, 4.0 * 3.0 * k_soft * a);
  config.zones.push_back(stiff);
  const Track track(config);
  const double ei = track.rail_section().bending_stiffness;
  const auto hetenyi_w0 = [&](double k) { return kLoad * std::pow(k / (4.0 * ei), 0.25) / (2.0 * k); };
  const std::int64_t soft_node = track.dofs().rail_node_of_sleeper(400);    // x = 20 m
  const std::int64_t stiff_node = track.dofs().rail_node_of_sleeper(1200);  // x = 60 m
  const double w_soft = node_load_deflection(track, soft_node)(track.dofs().rail_deflection(soft_node));
  const double w_stiff = node_load_deflection(track, stiff_node)(track.dofs().rail_deflection(stiff_node));
  EXPECT_NEAR(w_soft, hetenyi_w0(k_soft), 2e-7 * hetenyi_w0(k_soft));
  EXPECT_NEAR(w_stiff, hetenyi_w0(4.0 * k_soft), 8e-7 * hetenyi_w0(4.0 * k_soft));
  EXPECT_NEAR(w_stiff / w_soft, std::pow(4.0, -0.75), 1e-6);  // w0 ~ k^(-3/4)
}

// Ramp lengths halving towards 0: the static deflection under a load at the transition converges to
// the step's, and equals it bitwise once the ramp is shorter than the distance from `start` to the
// first sleeper past it (every sleeper then takes a step value: the values are sampled at sleepers).
TEST(VaryingTrack, ARampOfVanishingLengthConvergesToTheStep) {
  const auto deflection = [](double ramp) {
    Config config = winkler_config(40e6, 0.6, 101, BeamTheory::EulerBernoulli);
    ZoneParams zone;
    zone.name = "zone.1";
    zone.start = 30.1;  // 0.5 m before sleeper 51 at x = 30.6 m
    zone.end = 60.0;
    zone.ramp_in = ramp;
    for (const SupportKey key :
         {SupportKey::PadStiffness, SupportKey::BallastStiffness, SupportKey::FormationStiffness})
      zone.values.emplace_back(key, 4.0 * 3.0 * 40e6 * 0.6);
    config.zones.push_back(zone);
    const Track track(config);
    const std::int64_t node = track.dofs().rail_node_of_sleeper(50);
    return node_load_deflection(track, node)(track.dofs().rail_deflection(node));
  };
  const double step = deflection(0.0);
  double previous = std::abs(deflection(8.0) - step);
  EXPECT_GT(previous, 1e-3 * step);  // an 8 m ramp is a different track
  for (const double ramp : {4.0, 2.0, 1.0}) {
    const double difference = std::abs(deflection(ramp) - step);
    EXPECT_LT(difference, previous) << "ramp " << ramp << " m";
    previous = difference;
  }
  EXPECT_EQ(deflection(0.4), step);
  EXPECT_EQ(deflection(1e-6), step);
}

TEST(VaryingTrack, TheEndsTakeTheSupportAtEachEnd) {
  Config config;
  config.track.sleepers = 40;
  ZoneParams zone;
  zone.name = "zone.1";
  zone.start = 10.0;
  zone.end = 39 * 0.55;  // to the last sleeper
  zone.values = {{SupportKey::FormationStiffness, 520e6}, {SupportKey::SleeperMass, 160.0}};
  config.zones.push_back(zone);
  const Track track(config);
  Config right_uniform = config;
  right_uniform.zones.clear();
  right_uniform.formation.stiffness = 520e6;
  right_uniform.sleeper.mass = 160.0;
  Config left_uniform = config;
  left_uniform.zones.clear();
  const Track uniform_left(left_uniform), uniform_right(right_uniform);
  const EquivalentBeam left = track.end_beam(EndSide::Left), right = track.end_beam(EndSide::Right);
  EXPECT_EQ(left.foundation_modulus, uniform_left.end_beam(EndSide::Left).foundation_modulus);
  EXPECT_EQ(left.mass_per_length, uniform_left.end_beam(EndSide::Left).mass_per_length);
  EXPECT_EQ(right.foundation_modulus, uniform_right.end_beam(EndSide::Right).foundation_modulus);
  EXPECT_EQ(right.mass_per_length, uniform_right.end_beam(EndSide::Right).mass_per_length);
  EXPECT_GT(right.foundation_modulus, 1.2 * left.foundation_modulus);
}

TEST(VaryingTrack, WhatTheBeamSleeperAndTheMeshCannotTakeIsRefused) {
  Config config;
  config.track.sleepers = 20;
  config.sleeper.model = SleeperModel::Beam;
  ZoneParams zone;
  zone.name = "zone.1";
  zone.start = 2.0;
  zone.end = 4.0;
  zone.values = {{SupportKey::SleeperMass, 200.0}};
  config.zones.push_back(zone);
  try {
    const Track track(config);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "sleeper.mass");
    EXPECT_NE(std::string(e.what()).find("sleeper.model = beam"), std::string::npos) << e.what();
  }
  config.sleeper.model = SleeperModel::Rigid;
  // A zone that removes every spring under the sleepers: singular, named by sleeper.
  config.zones[0].values = {{SupportKey::PadStiffness, 0.0}, {SupportKey::BallastStiffness, 0.0}};
  try {
    const Track track(config);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sleeper 4 "), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace dati::model
