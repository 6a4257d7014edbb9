// A track whose sleeper spacing varies along the line (`sleeper_spacing` in a [zone.N]): the
// sleepers sit where the spacing puts them, each bay's rail elements divide it evenly, a zone over
// the whole track is the uniform track at the zone's spacing, statics far from a change of spacing
// approach Hetényi's value for the local foundation (support stiffness / spacing), the rail point
// and the contact patch interpolate across unequal elements, and the track defects find their
// sleepers and rail nodes by position.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <numeric>
#include <vector>

#include "model/input_error.hpp"
#include "model/rounding.hpp"
#include "model/track.hpp"
#include "tests/model_testing.hpp"

namespace dati::model {
namespace {

using testing::assemble;
using testing::max_relative_difference;
using testing::solve_static;
using testing::winkler_config;

constexpr double kLoad = 100e3;  // N

ZoneParams spacing_zone(double start, double end, double spacing, double ramp = 0.0) {
  ZoneParams zone;
  zone.name = "zone.1";
  zone.start = start;
  zone.end = end;
  zone.ramp_in = zone.ramp_out = ramp;
  zone.values = {{SupportKey::SleeperSpacing, spacing}};
  return zone;
}

// Sleeper 0 at x = 0, each next one the spacing further, the spacing taken at the sleeper that
// starts the bay: 0.6 m up to x = 6 m, then 0.4 m within [6, 9], then 0.6 m again.
TEST(Rounding, FloorAndCeilIndicesAreTheLibrarysForEveryKindOfValue) {
  // Integers, their neighbours a unit in the last place away, halves, negatives, zero of both
  // signs, and large ratios (a 100 km track's element index and beyond).
  std::vector<double> values = {
      0.0,    -0.0,    0.5,    -0.5,   1e-300, -1e-300, 4503599627370496.5, -4503599627370497.0,
      9.0e15, -9.0e15, 1.0e18, -1.0e18};
  for (int k = -1000; k <= 1000; ++k) {
    const double y = static_cast<double>(k);
    for (const double v : {y, std::nextafter(y, -1e300), std::nextafter(y, 1e300), y + 0.25, y - 0.75})
      values.push_back(v);
  }
  for (double y = 0.1; y < 2e6; y *= 1.37) {
    values.push_back(y);
    values.push_back(-y);
  }
  for (const double y : values) {
    EXPECT_EQ(floor_index(y), static_cast<std::int64_t>(std::floor(y))) << y;
    EXPECT_EQ(ceil_index(y), static_cast<std::int64_t>(std::ceil(y))) << y;
  }
  EXPECT_GT(values.size(), 10000u);
}

TEST(SpacedTrack, SleepersSitWhereTheSpacingPutsThemAndTheBaysElementsDivideThemEvenly) {
  Config config;
  config.track.sleepers = 40;
  config.track.sleeper_spacing = 0.6;
  config.track.elements_per_bay = 3;
  config.zones.push_back(spacing_zone(6.0, 9.0, 0.4));
  const Track track(config);
  ASSERT_TRUE(track.spaced());
  std::vector<double> expected{0.0};
  while (expected.size() < 40) {
    const double x = expected.back();
    expected.push_back(x + (x >= 6.0 - 1e-9 && x <= 9.0 + 1e-9 ? 0.4 : 0.6));
  }
  for (std::int64_t i = 0; i < 40; ++i)
    EXPECT_NEAR(track.sleeper_x(i), expected[static_cast<std::size_t>(i)], 1e-12);
  EXPECT_EQ(sleeper_positions(config), track.supports().positions());
  EXPECT_EQ(track_length(config), track.length());
  EXPECT_EQ(sleeper_position(config, 17), track.sleeper_x(17));
  EXPECT_NEAR(track.shortest_element_length(), 0.4 / 3.0, 1e-12);
  EXPECT_NEAR(track.longest_element_length(), 0.6 / 3.0, 1e-12);
  EXPECT_NEAR(track.tributary_length(10), 0.5 * (track.bay_length(9) + track.bay_length(10)), 0.0);
  EXPECT_EQ(track.tributary_length(0), track.bay_length(0));
  // Rail nodes: over each sleeper exactly its x, the bay's inner nodes evenly between.
  for (std::int64_t bay = 0; bay + 1 < 40; ++bay) {
    const std::int64_t node = track.dofs().rail_node_of_sleeper(bay);
    EXPECT_EQ(track.rail_node_x(node), track.sleeper_x(bay));
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(track.element_length(node + k), track.bay_length(bay) / 3.0, 1e-15);
      EXPECT_NEAR(track.rail_node_x(node + k + 1) - track.rail_node_x(node + k), track.bay_length(bay) / 3.0,
                  1e-12);
    }
  }
  // rail_element_at: the element whose nodes bracket x, everywhere along the track.
  for (double x = 0.0; x <= track.length(); x += 0.0137) {
    const std::int64_t e = track.rail_element_at(x);
    EXPECT_LE(track.rail_node_x(e), x + 1e-12) << x;
    EXPECT_GE(track.rail_node_x(e + 1), x - 1e-12) << x;
  }
  EXPECT_EQ(track.rail_element_at(track.length()), track.dofs().rail_nodes() - 2);
  // The support chain is the same; the foundation modulus follows the spacing.
  EXPECT_NEAR(track.foundation_modulus(14) / track.foundation_modulus(2), 0.6 / 0.4,
              1e-12);  // x = 7.6 m, 3 m
}

// A zone over the whole track at 0.5 m is the uniform track at 0.5 m: the matrices agree to round-off
// (the positions are sums of the spacing, not i * spacing), and so do the rail points.
TEST(SpacedTrack, AZoneOverTheWholeTrackIsTheUniformTrackAtTheZonesSpacing) {
  Config spaced;
  spaced.track.sleepers = 30;
  spaced.track.elements_per_bay = 2;
  spaced.ballast.shear_stiffness = 30e6;
  spaced.zones.push_back(spacing_zone(0.0, 1000.0, 0.5));
  Config uniform = spaced;
  uniform.zones.clear();
  uniform.track.sleeper_spacing = 0.5;
  const Track a(spaced), b(uniform);
  ASSERT_TRUE(a.spaced());
  ASSERT_FALSE(b.spaced());
  EXPECT_NEAR(a.length(), b.length(), 1e-12);
  const auto ka = assemble(a), kb = assemble(b);
  EXPECT_LE(max_relative_difference(ka.K, kb.K), 1e-12);
  EXPECT_LE(max_relative_difference(ka.M, kb.M), 1e-12);
  EXPECT_LE(max_relative_difference(ka.C, kb.C), 1e-12);
  for (const double x : {0.0, 0.13, 3.7, 7.25, 14.5}) {
    const RailPoint pa = a.rail_point(x), pb = b.rail_point(x);
    EXPECT_EQ(pa.element, pb.element);
    for (std::size_t k = 0; k < 4; ++k) EXPECT_NEAR(pa.weights[k], pb.weights[k], 1e-12);
    EXPECT_NEAR(pa.interior_compliance, pb.interior_compliance, 1e-12 * std::abs(pb.interior_compliance));
  }
  EXPECT_EQ(a.end_beam(EndSide::Left).foundation_modulus, b.end_beam(EndSide::Left).foundation_modulus);
  EXPECT_NEAR(a.end_beam(EndSide::Right).mass_per_length, b.end_beam(EndSide::Right).mass_per_length, 1e-12);
}

// Sleepers at a = 0.05 m, then at a / 2 past x = 40 m with the same support springs: the foundation
// modulus k = K / a doubles there. 20 m from the change each side approaches Hetényi's w(0) =
// P beta / 2k for its own k (the lumping error O((beta a)^4), 6.8e-8 on the soft side as in the
// uniform Hetényi test, less on the dense side; bounds as tests/model_track_varying_test.cpp).
TEST(SpacedTrack, FarFromAChangeOfSpacingEachSideApproachesHetenyiForItsOwnFoundation) {
  const double k = 40e6, a = 0.05;
  Config config = winkler_config(k, a, 801 + 1600, BeamTheory::EulerBernoulli);  // 40 m + 40 m
  config.zones.push_back(spacing_zone(40.0 - 1e-6, 1e3, a / 2.0));
  const Track track(config);
  ASSERT_NEAR(track.length(), 80.0, 1e-6);
  const double ei = track.rail_section().bending_stiffness;
  const auto hetenyi_w0 = [&](double modulus) {
    return kLoad * std::pow(modulus / (4.0 * ei), 0.25) / (2.0 * modulus);
  };
  const auto deflection = [&](std::int64_t sleeper) {
    const std::int64_t node = track.dofs().rail_node_of_sleeper(sleeper);
    Eigen::VectorXd f = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(track.dofs().size()));
    f(track.dofs().rail_deflection(node)) = kLoad;
    return solve_static(track, f)(track.dofs().rail_deflection(node));
  };
  EXPECT_NEAR(track.sleeper_x(400), 20.0, 1e-9);
  EXPECT_NEAR(track.sleeper_x(1600), 60.0, 1e-6);
  const double w_wide = deflection(400), w_dense = deflection(1600);
  EXPECT_NEAR(w_wide, hetenyi_w0(k), 2e-7 * hetenyi_w0(k));
  EXPECT_NEAR(w_dense, hetenyi_w0(2.0 * k), 8e-7 * hetenyi_w0(2.0 * k));
}

// Across the change of spacing a bay's elements differ from the next bay's: the rail point's
// weights still reproduce a rigid translation (the w weights sum to 1) and a patch over both
// elements averages it to 1 as well; the patch's weights are the mean of the point weights.
TEST(SpacedTrack, TheRailPointAndTheContactPatchInterpolateAcrossUnequalElements) {
  Config config;
  config.track.sleepers = 40;
  config.track.elements_per_bay = 1;
  config.zones.push_back(spacing_zone(5.5, 12.0, 0.3));
  const Track track(config);
  const std::int64_t change = 10;  // sleeper 10 at 5.5 m: its bay is 0.3 m, the one before 0.55 m
  ASSERT_NEAR(track.bay_length(change - 1), 0.55, 1e-12);
  ASSERT_NEAR(track.bay_length(change), 0.3, 1e-12);
  const double x0 = track.sleeper_x(change);
  for (const double x : {x0 - 0.2, x0 - 1e-9, x0, x0 + 0.1}) {
    const RailPoint p = track.rail_point(x);
    EXPECT_NEAR(p.weights[0] + p.weights[2], 1.0, 1e-12) << x;
  }
  const double half = 0.1;  // the patch straddles the sleeper: 0.06 m left, 0.14 m right
  const RailPatch patch = track.rail_patch(x0 + 0.04, half);
  ASSERT_EQ(patch.elements, 2);
  double translation = 0.0;
  for (int node = 0; node <= patch.elements; ++node)
    translation += patch.weights[static_cast<std::size_t>(2 * node)];
  EXPECT_NEAR(translation, 1.0, 1e-12);
  // The mean of the point weights over the patch (many points) is the patch's weight.
  double mean_w = 0.0;
  const int samples = 20000;
  for (int s = 0; s < samples; ++s) {
    const double x = x0 + 0.04 - half + 2.0 * half * (s + 0.5) / samples;
    const RailPoint p = track.rail_point(x);
    if (p.element == change) mean_w += p.weights[0];      // node over sleeper 10 is the left node
    if (p.element == change - 1) mean_w += p.weights[2];  // ... the right node of the element before
  }
  mean_w /= samples;
  EXPECT_NEAR(patch.weights[2], mean_w, 1e-6);
  // The patch may be no longer than the shortest element.
  EXPECT_THROW(track.rail_patch(x0, 0.16), InputError);
}

// Defects find their sleepers by position: a range [6, 7] m holds the sleepers the spacing put
// there, and a rail joint at x goes to the nearest rail node of the bay holding x.
TEST(SpacedTrack, TrackDefectsFindTheirSleepersAndNodesByPosition) {
  Config config;
  config.track.sleepers = 40;
  config.track.elements_per_bay = 2;
  config.zones.push_back(spacing_zone(5.5, 12.0, 0.25));
  TrackDefectParams ballast;
  ballast.name = "defect.1";
  ballast.type = TrackDefectType::Ballast;
  ballast.start = 6.0;
  ballast.end = 7.0;
  ballast.stiffness_factor = 0.5;
  config.defects.push_back(ballast);
  TrackDefectParams joint;
  joint.name = "defect.2";
  joint.type = TrackDefectType::RailJoint;
  joint.x = 6.3;
  joint.bending_factor = 0.5;
  config.defects.push_back(joint);
  const Track track(config);
  std::vector<std::int64_t> hit;
  for (const auto& [sleeper, m] : track.defects().supports) hit.push_back(sleeper);
  std::vector<std::int64_t> expected;
  for (std::int64_t i = 0; i < 40; ++i)
    if (track.sleeper_x(i) >= 6.0 - 1e-9 && track.sleeper_x(i) <= 7.0 + 1e-9) expected.push_back(i);
  EXPECT_EQ(hit, expected);
  EXPECT_EQ(expected.size(), 5u);  // 6.0, 6.25, 6.5, 6.75, 7.0
  ASSERT_EQ(track.defects().joints.size(), 1u);
  const std::int64_t node = track.defects().joints[0].first;
  EXPECT_NEAR(track.rail_node_x(node), 6.25, 1e-9);  // nodes every 0.125 m: 6.25 is nearest to 6.3
}

}  // namespace
}  // namespace dati::model
