// The track's support along the line (model/support_profile.hpp): zones (steps, ramps, touching and
// overlapping zones, the errors), zones that change the sleeper spacing (the positions and the track's
// length), measured tables (by x with linear interpolation, by sleeper, under a zone), the random
// fields (the standard Gaussian AR(1) sequence's mean, variance and correlation; lognormal and normal
// fields through the profile; seeds; ranges; a field on a zone; irregular spacing; a negative normal
// field) and the memory the profile holds.
//
// Statistical tolerances: the sequences are AR(1) with lag-1 correlation r, so the sample mean has
// the standard error of n_eff = n (1 - r) / (1 + r) independent draws; the sample variance is held
// to sqrt(2 / n_eff) (relative; conservative, the AR(1) value is sqrt(2 (1 + r^2) / (n (1 - r^2))));
// the lag-k sample correlation to Bartlett's AR(1) standard error
// sqrt(((1 + r^2)(1 - r^(2k)) / (1 - r^2) - 2 k r^(2k)) / n). Every statistical check allows five
// standard errors. The seeds are fixed, so the checks are deterministic; the tolerances say how far
// a correct generator could stray.
#include "model/support_profile.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "model/input_error.hpp"

namespace dati::model {
namespace {

using ::testing::HasSubstr;

constexpr double kUniformBallast = 70e6;  // BallastParams' default stiffness (N/m)

/// A track of `sleepers` sleepers at `spacing`, the other keys at their defaults.
Config track_config(std::int64_t sleepers, double spacing) {
  Config config;
  config.track.sleepers = sleepers;
  config.track.sleeper_spacing = spacing;
  config.ballast.stiffness = kUniformBallast;
  return config;
}

ZoneParams zone(const std::string& name, double start, double end,
                std::vector<std::pair<SupportKey, double>> values, double ramp_in = 0.0,
                double ramp_out = 0.0) {
  ZoneParams z;
  z.name = name;
  z.start = start;
  z.end = end;
  z.ramp_in = ramp_in;
  z.ramp_out = ramp_out;
  z.values = std::move(values);
  return z;
}

SupportFieldParams field(const std::string& name, FieldDistribution distribution, double cov,
                         std::int64_t seed, double correlation_length = 3.0) {
  SupportFieldParams f;
  f.name = name;
  f.key = SupportKey::BallastStiffness;
  f.distribution = distribution;
  f.cov = cov;
  f.seed = seed;
  f.correlation_length = correlation_length;
  return f;
}

std::vector<double> column(const SupportProfile& profile, SupportKey key) {
  const std::span<const double> v = profile.values(key);
  return {v.begin(), v.end()};
}

double mean_of(std::span<const double> v) {
  double sum = 0.0;
  for (const double x : v) sum += x;
  return sum / static_cast<double>(v.size());
}

double variance_of(std::span<const double> v) {
  const double m = mean_of(v);
  double sum = 0.0;
  for (const double x : v) sum += (x - m) * (x - m);
  return sum / static_cast<double>(v.size() - 1);
}

/// The lag-k sample autocorrelation sum (v_i - m)(v_{i+k} - m) / sum (v_i - m)^2.
double autocorrelation(std::span<const double> v, std::size_t lag) {
  const double m = mean_of(v);
  double num = 0.0, den = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    den += (v[i] - m) * (v[i] - m);
    if (i + lag < v.size()) num += (v[i] - m) * (v[i + lag] - m);
  }
  return num / den;
}

double effective_size(double n, double r) {
  return n * (1.0 - r) / (1.0 + r);
}

/// Bartlett's standard error of the lag-k sample autocorrelation of an AR(1) sequence (lag-1
/// correlation r) of n values.
double bartlett_se(double n, double r, int lag) {
  const double r2k = std::pow(r, 2.0 * lag);
  return std::sqrt(((1.0 + r * r) * (1.0 - r2k) / (1.0 - r * r) - 2.0 * lag * r2k) / n);
}

// ------------------------------------------------------------------------------------------------
// Zones

// 101 sleepers at 0.5 m: x_i = i / 2 exactly, the track from 0 to 50 m.
TEST(SupportProfileZones, AStepZoneSetsTheValueOnItsSleepersOnly) {
  Config config = track_config(101, 0.5);
  config.zones.push_back(zone("zone.1", 10.0, 20.0, {{SupportKey::BallastStiffness, 140e6}}));
  const SupportProfile profile(config);
  ASSERT_EQ(profile.varied_keys(), std::vector<SupportKey>{SupportKey::BallastStiffness});
  EXPECT_FALSE(profile.uniform());
  EXPECT_FALSE(profile.spaced());
  ASSERT_EQ(profile.values(SupportKey::BallastStiffness).size(), 101u);
  for (std::int64_t i = 0; i < 101; ++i) {
    const double x = 0.5 * static_cast<double>(i);
    const double expected = (x >= 10.0 && x <= 20.0) ? 140e6 : kUniformBallast;
    EXPECT_EQ(profile.value(SupportKey::BallastStiffness, i), expected) << "sleeper " << i;
    EXPECT_EQ(profile.values(SupportKey::BallastStiffness)[static_cast<std::size_t>(i)], expected);
  }
  // The keys no zone names keep their uniform value and hold nothing.
  EXPECT_FALSE(profile.varies(SupportKey::PadStiffness));
  EXPECT_TRUE(profile.values(SupportKey::PadStiffness).empty());
  EXPECT_EQ(profile.value(SupportKey::PadStiffness, 30), config.pad.stiffness);
  EXPECT_EQ(profile.uniform_value(SupportKey::BallastStiffness), kUniformBallast);
}

TEST(SupportProfileZones, RampsGoLinearlyFromTheOutsideValueToTheZoneValue) {
  Config config = track_config(101, 0.5);
  // In over 4 m from x = 10, out over 2 m before x = 30: 70e6 -> 170e6 -> 70e6.
  config.zones.push_back(zone("zone.1", 10.0, 30.0, {{SupportKey::BallastStiffness, 170e6}}, 4.0, 2.0));
  const SupportProfile profile(config);
  const auto at = [&](double x) { return profile.value(SupportKey::BallastStiffness, std::lround(2.0 * x)); };
  const double tol = 1e-12 * 170e6;  // a few rounding steps of outside + (zone - outside) * weight
  EXPECT_EQ(at(9.5), kUniformBallast);
  EXPECT_NEAR(at(10.0), 70e6, tol);     // weight 0 at start
  EXPECT_NEAR(at(10.5), 82.5e6, tol);   // 1/8
  EXPECT_NEAR(at(11.0), 95e6, tol);     // 1/4
  EXPECT_NEAR(at(12.0), 120e6, tol);    // 1/2
  EXPECT_NEAR(at(13.5), 157.5e6, tol);  // 7/8
  EXPECT_EQ(at(14.0), 170e6);           // start + ramp_in: the zone's value
  EXPECT_EQ(at(20.0), 170e6);
  EXPECT_EQ(at(28.0), 170e6);         // end - ramp_out
  EXPECT_NEAR(at(28.5), 145e6, tol);  // 3/4
  EXPECT_NEAR(at(29.0), 120e6, tol);  // 1/2
  EXPECT_NEAR(at(29.5), 95e6, tol);   // 1/4
  EXPECT_NEAR(at(30.0), 70e6, tol);   // weight 0 at end
  EXPECT_EQ(at(30.5), kUniformBallast);
}

TEST(SupportProfileZones, TouchingZonesAreAllowedAndTheLaterStartWinsAtTheSharedBound) {
  Config config = track_config(101, 0.5);
  // Listed with the later zone first: the order of start decides, not the order of listing.
  config.zones.push_back(zone("zone.1", 20.0, 30.0, {{SupportKey::BallastStiffness, 200e6}}));
  config.zones.push_back(zone("zone.2", 10.0, 20.0, {{SupportKey::BallastStiffness, 100e6}}));
  const SupportProfile profile(config);
  EXPECT_EQ(profile.value(SupportKey::BallastStiffness, 19), kUniformBallast);  // x = 9.5
  EXPECT_EQ(profile.value(SupportKey::BallastStiffness, 20), 100e6);            // x = 10
  EXPECT_EQ(profile.value(SupportKey::BallastStiffness, 39), 100e6);            // x = 19.5
  EXPECT_EQ(profile.value(SupportKey::BallastStiffness, 40), 200e6);            // x = 20, shared
  EXPECT_EQ(profile.value(SupportKey::BallastStiffness, 60), 200e6);            // x = 30
  EXPECT_EQ(profile.value(SupportKey::BallastStiffness, 61), kUniformBallast);
}

// At the bound shared with an earlier zone, a ramped zone starts from the value so far (the earlier
// zone's), so that no sleeper drops to the uniform value between two stiffer zones.
TEST(SupportProfileZones, ARampAtASharedBoundStartsFromTheEarlierZonesValue) {
  Config config = track_config(101, 0.5);
  config.zones.push_back(zone("zone.1", 10.0, 20.0, {{SupportKey::BallastStiffness, 100e6}}));
  config.zones.push_back(zone("zone.2", 20.0, 30.0, {{SupportKey::BallastStiffness, 200e6}}, 2.0, 0.0));
  const SupportProfile profile(config);
  EXPECT_EQ(profile.value(SupportKey::BallastStiffness, 39), 100e6);  // x = 19.5
  // x = 20: zone.2 wins with weight 0, i.e. the value so far, zone.1's.
  EXPECT_EQ(profile.value(SupportKey::BallastStiffness, 40), 100e6);
  EXPECT_EQ(profile.value(SupportKey::BallastStiffness, 44), 200e6);  // x = 22
}

TEST(SupportProfileZones, OverlappingZonesSettingTheSameKeyAreRefusedNamingBoth) {
  Config config = track_config(101, 0.5);
  config.zones.push_back(
      zone("zone.1", 10.0, 20.0, {{SupportKey::PadStiffness, 500e6}, {SupportKey::BallastStiffness, 100e6}}));
  config.zones.push_back(zone("zone.2", 15.0, 25.0, {{SupportKey::BallastStiffness, 200e6}}));
  try {
    const SupportProfile profile(config);
    FAIL() << "overlapping zones on ballast.stiffness were accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_THAT(what, HasSubstr("zone.1"));
    EXPECT_THAT(what, HasSubstr("zone.2"));
    EXPECT_THAT(what, HasSubstr("ballast.stiffness"));
    EXPECT_THAT(e.key(), HasSubstr("ballast.stiffness"));
  }
  // Unnamed sections are called zone.N after their place in the list.
  for (ZoneParams& z : config.zones) z.name.clear();
  try {
    const SupportProfile profile(config);
    FAIL() << "overlapping zones on ballast.stiffness were accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("zone.1"));
    EXPECT_THAT(e.what(), HasSubstr("zone.2"));
  }
}

TEST(SupportProfileZones, OverlappingZonesSettingDifferentKeysBothApply) {
  Config config = track_config(101, 0.5);
  config.zones.push_back(zone("zone.1", 10.0, 20.0, {{SupportKey::PadStiffness, 500e6}}));
  config.zones.push_back(zone("zone.2", 15.0, 25.0, {{SupportKey::BallastStiffness, 200e6}}));
  const SupportProfile profile(config);
  EXPECT_EQ(profile.varied_keys(),
            (std::vector<SupportKey>{SupportKey::PadStiffness, SupportKey::BallastStiffness}));
  EXPECT_EQ(profile.value(SupportKey::PadStiffness, 36), 500e6);  // x = 18, both zones
  EXPECT_EQ(profile.value(SupportKey::BallastStiffness, 36), 200e6);
  EXPECT_EQ(profile.value(SupportKey::PadStiffness, 44), config.pad.stiffness);  // x = 22, zone.2 only
  EXPECT_EQ(profile.value(SupportKey::BallastStiffness, 44), 200e6);
  EXPECT_EQ(profile.value(SupportKey::BallastStiffness, 24), kUniformBallast);  // x = 12, zone.1 only
}

TEST(SupportProfileZones, RampsLongerThanTheZoneAreRefused) {
  for (const auto& [ramp_in, ramp_out] : {std::pair{11.0, 0.0}, std::pair{0.0, 10.5}, std::pair{6.0, 6.0}}) {
    Config config = track_config(101, 0.5);
    config.zones.push_back(
        zone("zone.1", 10.0, 20.0, {{SupportKey::BallastStiffness, 100e6}}, ramp_in, ramp_out));
    try {
      const SupportProfile profile(config);
      ADD_FAILURE() << "ramps " << ramp_in << " + " << ramp_out << " on a 10 m zone were accepted";
    } catch (const InputError& e) {
      EXPECT_THAT(e.key(), HasSubstr("zone.1"));
      EXPECT_THAT(e.what(), HasSubstr("ramp"));
    }
  }
  // Exactly the zone's length is allowed (a triangle).
  Config config = track_config(101, 0.5);
  config.zones.push_back(zone("zone.1", 10.0, 20.0, {{SupportKey::BallastStiffness, 170e6}}, 5.0, 5.0));
  const SupportProfile profile(config);
  EXPECT_EQ(profile.value(SupportKey::BallastStiffness, 30), 170e6);                   // x = 15, the apex
  EXPECT_NEAR(profile.value(SupportKey::BallastStiffness, 25), 120e6, 1e-12 * 170e6);  // x = 12.5
}

TEST(SupportProfileZones, AZoneOfNoLengthIsRefused) {
  Config config = track_config(101, 0.5);
  config.zones.push_back(zone("zone.1", 20.0, 20.0, {{SupportKey::BallastStiffness, 100e6}}));
  try {
    const SupportProfile profile(config);
    FAIL() << "a zone from 20 to 20 m was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "zone.1.start");
    EXPECT_THAT(e.what(), HasSubstr("start < end"));
  }
}

// A zone with end < start is refused naming start and end (before any ramp check).
TEST(SupportProfileZones, AZoneEndingBeforeItsStartIsRefusedNamingStartAndEnd) {
  Config config = track_config(101, 0.5);
  config.zones.push_back(zone("zone.1", 20.0, 10.0, {{SupportKey::BallastStiffness, 100e6}}));
  try {
    const SupportProfile profile(config);
    FAIL() << "a zone from 20 to 10 m was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "zone.1.start");
    EXPECT_THAT(e.what(), HasSubstr("start < end"));
  }
}

TEST(SupportProfileZones, AZoneStartingBeyondTheTrackIsRefused) {
  Config config = track_config(101, 0.5);  // 0 to 50 m
  config.zones.push_back(zone("zone.1", 50.5, 60.0, {{SupportKey::BallastStiffness, 100e6}}));
  try {
    const SupportProfile profile(config);
    FAIL() << "a zone from 50.5 m on a 50 m track was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "zone.1.start");
    EXPECT_THAT(e.what(), HasSubstr("50.5"));
  }
  // Starting at the last sleeper, ending beyond the track: that sleeper only.
  config.zones.front().start = 50.0;
  const SupportProfile profile(config);
  EXPECT_EQ(profile.value(SupportKey::BallastStiffness, 100), 100e6);
  EXPECT_EQ(profile.value(SupportKey::BallastStiffness, 99), kUniformBallast);
}

TEST(SupportProfileZones, AZoneOverTheWholeTrackGivesEverySleeperExactlyItsValue) {
  Config config = track_config(997, 0.6);  // x_i = 0.6 i, not exact in binary
  const double value = 0.1 * 3.0 * 1e8;    // 30000000.000000004: bits that a rounding would lose
  config.zones.push_back(zone("zone.1", 0.0, 0.6 * 996, {{SupportKey::FormationStiffness, value}}));
  const SupportProfile profile(config);
  const std::span<const double> v = profile.values(SupportKey::FormationStiffness);
  ASSERT_EQ(v.size(), 997u);
  for (std::size_t i = 0; i < v.size(); ++i) ASSERT_EQ(v[i], value) << "sleeper " << i;
}

TEST(SupportProfileZones, AZoneValueThatIsNegativeIsRefusedNamingTheKey) {
  Config config = track_config(101, 0.5);
  config.zones.push_back(zone("zone.1", 10.0, 20.0, {{SupportKey::BallastStiffness, -5e6}}));
  EXPECT_THROW(
      {
        try {
          const SupportProfile profile(config);
        } catch (const InputError& e) {
          EXPECT_THAT(e.what(), HasSubstr("ballast.stiffness"));
          throw;
        }
      },
      InputError);
}

// ------------------------------------------------------------------------------------------------
// Zones that change the sleeper spacing

TEST(SupportProfileSpacing, TheSpacingOfAZoneAppliesToTheBaysItsSleepersStart) {
  // 201 sleepers at 0.6 m (120 m); from 30 m to 60 m the bays are 0.3 m.
  Config config = track_config(201, 0.6);
  config.zones.push_back(zone("zone.1", 30.0, 60.0, {{SupportKey::SleeperSpacing, 0.3}}));
  const SupportProfile profile(config);
  ASSERT_TRUE(profile.spaced());
  EXPECT_FALSE(profile.uniform());
  const std::vector<double>& x = profile.positions();
  ASSERT_EQ(x.size(), 201u);
  // x_{i+1} = x_i + s(x_i): sleepers 0..50 at 0.6 i (x_50 = 30, in the zone), then 0.3 m bays up to
  // sleeper 150 at 60 (on the end, still in the zone: its bay is 0.3 m too), then 0.6 m from 60.3.
  const double tol = 1e-9;  // sums of 200 spacings
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double k = static_cast<double>(i);
    const double expected = i <= 50 ? 0.6 * k : i <= 151 ? 30.0 + 0.3 * (k - 50.0) : 60.3 + 0.6 * (k - 151.0);
    ASSERT_NEAR(x[i], expected, tol) << "sleeper " << i;
  }
  for (std::size_t i = 0; i + 1 < x.size(); ++i) {
    const double s = (x[i] >= 30.0 - tol && x[i] <= 60.0 + tol) ? 0.3 : 0.6;
    ASSERT_NEAR(x[i + 1] - x[i], s, tol) << "bay after sleeper " << i;
  }
  // 101 bays of 0.3 m instead of 0.6 m: 30.3 m shorter than the uniform 120 m.
  EXPECT_NEAR(x.back(), 120.0 - 101 * 0.3, tol);
  EXPECT_FALSE(profile.varies(SupportKey::BallastStiffness));
}

TEST(SupportProfileSpacing, OtherKeysAreSampledAtTheSleepersActualPositions) {
  Config config = track_config(201, 0.6);
  config.zones.push_back(zone("zone.1", 30.0, 60.0, {{SupportKey::SleeperSpacing, 0.3}}));
  config.zones.push_back(zone("zone.2", 70.0, 80.0, {{SupportKey::BallastStiffness, 100e6}}));
  const SupportProfile profile(config);
  const std::vector<double>& x = profile.positions();
  ASSERT_EQ(x.size(), 201u);
  int inside = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const bool in = x[i] >= 70.0 - 1e-9 && x[i] <= 80.0 + 1e-9;
    inside += in ? 1 : 0;
    EXPECT_EQ(profile.value(SupportKey::BallastStiffness, static_cast<std::int64_t>(i)),
              in ? 100e6 : kUniformBallast)
        << "sleeper " << i << " at x = " << x[i];
  }
  EXPECT_EQ(inside, 16);  // 60.3 + 0.6 k for k = 17 (70.5 m) to 32 (79.5 m)
}

TEST(SupportProfileSpacing, NoPositionsAreHeldWhenTheSpacingDoesNotVary) {
  Config config = track_config(201, 0.6);
  config.zones.push_back(zone("zone.1", 30.0, 60.0, {{SupportKey::BallastStiffness, 100e6}}));
  config.fields.push_back(field("field.1", FieldDistribution::Lognormal, 0.2, 3));
  const SupportProfile profile(config);
  EXPECT_FALSE(profile.spaced());
  EXPECT_TRUE(profile.positions().empty());
}

TEST(SupportProfileSpacing, ANonPositiveSpacingIsRefused) {
  Config config = track_config(201, 0.6);
  config.zones.push_back(zone("zone.1", 30.0, 60.0, {{SupportKey::SleeperSpacing, 0.0}}));
  EXPECT_THROW(SupportProfile{config}, InputError);
}

// ------------------------------------------------------------------------------------------------
// Measured tables

TEST(SupportProfileTable, RowsAtXAreInterpolatedLinearlyAndTheUniformValueHoldsOutside) {
  Config config = track_config(101, 0.5);
  SupportTableParams table;
  table.file = "supports.csv";
  table.position = {10.0, 20.0, 30.0};
  table.columns = {{SupportKey::BallastStiffness, {100e6, 200e6, 50e6}}};
  config.support_table = table;
  const SupportProfile profile(config);
  const auto at = [&](double x) { return profile.value(SupportKey::BallastStiffness, std::lround(2.0 * x)); };
  const double tol = 1e-12 * 200e6;
  EXPECT_EQ(at(0.0), kUniformBallast);
  EXPECT_EQ(at(9.5), kUniformBallast);
  EXPECT_NEAR(at(10.0), 100e6, tol);
  EXPECT_NEAR(at(12.5), 125e6, tol);
  EXPECT_NEAR(at(15.0), 150e6, tol);  // the midpoint of the first two rows
  EXPECT_NEAR(at(20.0), 200e6, tol);
  EXPECT_NEAR(at(25.0), 125e6, tol);  // the midpoint of the last two rows
  EXPECT_NEAR(at(27.5), 87.5e6, tol);
  EXPECT_NEAR(at(30.0), 50e6, tol);
  EXPECT_EQ(at(30.5), kUniformBallast);
  EXPECT_EQ(at(50.0), kUniformBallast);
  EXPECT_EQ(profile.varied_keys(), std::vector<SupportKey>{SupportKey::BallastStiffness});
}

TEST(SupportProfileTable, RowsBySleeperSetTheirSleepersOnly) {
  Config config = track_config(101, 0.5);
  SupportTableParams table;
  table.by_sleeper = true;
  table.position = {3.0, 7.0, 8.0};
  table.columns = {{SupportKey::PadStiffness, {100e6, 200e6, 300e6}}};
  config.support_table = table;
  const SupportProfile profile(config);
  for (std::int64_t i = 0; i < 101; ++i) {
    const double expected = i == 3 ? 100e6 : i == 7 ? 200e6 : i == 8 ? 300e6 : config.pad.stiffness;
    EXPECT_EQ(profile.value(SupportKey::PadStiffness, i), expected) << "sleeper " << i;
  }
}

TEST(SupportProfileTable, AZoneOverTheTableWinsInsideAndRampsFromTheTablesValue) {
  Config config = track_config(101, 0.5);
  SupportTableParams table;
  table.position = {0.0, 50.0};
  table.columns = {{SupportKey::BallastStiffness, {50e6, 150e6}}};  // 50e6 + 2e6 x
  config.support_table = table;
  config.zones.push_back(zone("zone.1", 20.0, 30.0, {{SupportKey::BallastStiffness, 300e6}}, 4.0, 4.0));
  const SupportProfile profile(config);
  const auto at = [&](double x) { return profile.value(SupportKey::BallastStiffness, std::lround(2.0 * x)); };
  const auto table_at = [](double x) { return 50e6 + 2e6 * x; };
  const double tol = 1e-12 * 300e6;
  EXPECT_NEAR(at(10.0), table_at(10.0), tol);
  EXPECT_NEAR(at(19.5), table_at(19.5), tol);
  EXPECT_NEAR(at(20.0), table_at(20.0), tol);  // weight 0
  EXPECT_NEAR(at(21.0), table_at(21.0) + (300e6 - table_at(21.0)) * 0.25, tol);
  EXPECT_NEAR(at(22.0), table_at(22.0) + (300e6 - table_at(22.0)) * 0.5, tol);  // 197e6
  EXPECT_EQ(at(24.0), 300e6);
  EXPECT_EQ(at(25.0), 300e6);
  EXPECT_EQ(at(26.0), 300e6);
  EXPECT_NEAR(at(27.0), table_at(27.0) + (300e6 - table_at(27.0)) * 0.75, tol);
  EXPECT_NEAR(at(30.0), table_at(30.0), tol);
  EXPECT_NEAR(at(40.0), table_at(40.0), tol);
}

// ------------------------------------------------------------------------------------------------
// Random fields

constexpr std::size_t kPoints = 200000;
constexpr double kSpacing = 0.6;
constexpr double kLength = 3.0;

std::vector<double> regular_positions(std::size_t n, double spacing) {
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i) x[i] = spacing * static_cast<double>(i);
  return x;
}

TEST(StandardGaussianField, HasMeanZeroVarianceOneAndExponentialCorrelation) {
  const std::vector<double> x = regular_positions(kPoints, kSpacing);
  const std::vector<double> g = standard_gaussian_field(x, kLength, 11);
  ASSERT_EQ(g.size(), kPoints);
  const double n = static_cast<double>(kPoints);
  const double r = std::exp(-kSpacing / kLength);
  const double n_eff = effective_size(n, r);                       // ~ 19 900
  EXPECT_NEAR(mean_of(g), 0.0, 5.0 / std::sqrt(n_eff));            // +- 0.035
  EXPECT_NEAR(variance_of(g), 1.0, 5.0 * std::sqrt(2.0 / n_eff));  // +- 0.050
  for (const int lag : {1, 5, 20}) {
    const double expected = std::exp(-lag * kSpacing / kLength);
    EXPECT_NEAR(autocorrelation(g, static_cast<std::size_t>(lag)), expected, 5.0 * bartlett_se(n, r, lag))
        << "lag " << lag;
  }
  // Every value finite; the first is a standard normal draw like the others (stationary start).
  for (const double v : g) ASSERT_TRUE(std::isfinite(v));
}

TEST(StandardGaussianField, IsReproducibleFromItsSeed) {
  const std::vector<double> x = regular_positions(1000, kSpacing);
  const std::vector<double> a = standard_gaussian_field(x, kLength, 5);
  const std::vector<double> b = standard_gaussian_field(x, kLength, 5);
  const std::vector<double> c = standard_gaussian_field(x, kLength, 6);
  EXPECT_EQ(a, b);
  std::size_t differ = 0;
  for (std::size_t i = 0; i < a.size(); ++i) differ += a[i] != c[i] ? 1 : 0;
  EXPECT_EQ(differ, a.size());
}

TEST(SupportProfileField, ALognormalFieldHasTheMeanCovAndLogMomentsAsked) {
  Config config = track_config(static_cast<std::int64_t>(kPoints), kSpacing);
  SupportFieldParams f = field("field.1", FieldDistribution::Lognormal, 0.3, 7, kLength);
  f.mean = 70e6;
  config.fields.push_back(f);
  const SupportProfile profile(config);
  const std::vector<double> v = column(profile, SupportKey::BallastStiffness);
  ASSERT_EQ(v.size(), kPoints);
  for (const double value : v) ASSERT_GT(value, 0.0);

  // ln(values) = mu + sigma g: the Gaussian field, with the header's mu and sigma.
  const double sigma2 = std::log(1.0 + 0.3 * 0.3);
  const double mu = std::log(70e6) - 0.5 * sigma2;
  std::vector<double> logs(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) logs[i] = std::log(v[i]);
  const double n = static_cast<double>(kPoints);
  const double r = std::exp(-kSpacing / kLength);
  const double n_eff = effective_size(n, r);
  EXPECT_NEAR(mean_of(logs), mu, 5.0 * std::sqrt(sigma2 / n_eff));
  EXPECT_NEAR(variance_of(logs), sigma2, 5.0 * sigma2 * std::sqrt(2.0 / n_eff));
  EXPECT_NEAR(autocorrelation(logs, 1), r, 5.0 * bartlett_se(n, r, 1));
  // And exactly: ln(values) = mu + sigma g, g the standard field at the sleepers from the seed
  // (F / uniform times the uniform value: a few rounding steps).
  const std::vector<double> g = standard_gaussian_field(regular_positions(kPoints, kSpacing), kLength, 7);
  for (std::size_t i = 0; i < v.size(); ++i) ASSERT_NEAR(logs[i], mu + std::sqrt(sigma2) * g[i], 1e-12) << i;

  // The values themselves: mean 70e6 and cov 0.3. The lognormal values are less correlated than g
  // (so n_eff is conservative); the sample variance's error carries the lognormal's kurtosis
  // kappa = w^4 + 2 w^3 + 3 w^2 - 3, w = exp(sigma^2): relative SE sqrt((kappa - 1) / n_eff), of
  // the sample standard deviation half that.
  const double w = std::exp(sigma2);
  const double kappa = w * w * w * w + 2.0 * w * w * w + 3.0 * w * w - 3.0;
  const double mean = mean_of(v);
  const double cov = std::sqrt(variance_of(v)) / mean;
  EXPECT_NEAR(mean, 70e6, 5.0 * 0.3 * 70e6 / std::sqrt(n_eff));  // +- 1.1 %
  const double cov_se = 0.3 * std::sqrt((kappa - 1.0) / (4.0 * n_eff) + 0.09 / n_eff);
  EXPECT_NEAR(cov, 0.3, 5.0 * cov_se);  // +- 0.011
}

TEST(SupportProfileField, ANormalFieldHasTheMeanAndStandardDeviationAsked) {
  Config config = track_config(static_cast<std::int64_t>(kPoints), kSpacing);
  SupportFieldParams f = field("field.1", FieldDistribution::Normal, 0.1, 8, kLength);
  config.fields.push_back(f);  // mean: the uniform value 70e6
  const SupportProfile profile(config);
  const std::vector<double> v = column(profile, SupportKey::BallastStiffness);
  ASSERT_EQ(v.size(), kPoints);
  const double n = static_cast<double>(kPoints);
  const double r = std::exp(-kSpacing / kLength);
  const double n_eff = effective_size(n, r);
  const double sd = 0.1 * 70e6;
  EXPECT_NEAR(mean_of(v), 70e6, 5.0 * sd / std::sqrt(n_eff));                           // +- 0.35 %
  EXPECT_NEAR(std::sqrt(variance_of(v)), sd, 5.0 * sd * std::sqrt(2.0 / n_eff) / 2.0);  // +- 2.5 %
  EXPECT_NEAR(autocorrelation(v, 1), r, 5.0 * bartlett_se(n, r, 1));
  for (const double value : v) ASSERT_GT(value, 0.0);
}

TEST(SupportProfileField, AFieldsMeanIsTheMeanOfItsValuesWhereNothingElseActs) {
  // value = uniform * F / uniform = F: the values have the field's mean, not the uniform value.
  Config config = track_config(20000, kSpacing);
  SupportFieldParams f = field("field.1", FieldDistribution::Lognormal, 0.2, 9, kLength);
  f.mean = 100e6;
  config.fields.push_back(f);
  const SupportProfile profile(config);
  const std::vector<double> v = column(profile, SupportKey::BallastStiffness);
  const double n_eff = effective_size(20000.0, std::exp(-kSpacing / kLength));
  EXPECT_NEAR(mean_of(v), 100e6, 5.0 * 0.2 * 100e6 / std::sqrt(n_eff));  // +- 4.5 %
}

TEST(SupportProfileField, TheSameSeedGivesTheSameBitsAndAnotherSeedOtherValues) {
  Config config = track_config(2000, kSpacing);
  config.fields.push_back(field("field.1", FieldDistribution::Lognormal, 0.3, 7));
  const std::vector<double> a = column(SupportProfile(config), SupportKey::BallastStiffness);
  const std::vector<double> b = column(SupportProfile(config), SupportKey::BallastStiffness);
  config.fields.front().seed = 8;
  const std::vector<double> c = column(SupportProfile(config), SupportKey::BallastStiffness);
  ASSERT_EQ(a.size(), 2000u);
  EXPECT_EQ(a, b);
  std::size_t differ = 0;
  for (std::size_t i = 0; i < a.size(); ++i) differ += a[i] != c[i] ? 1 : 0;
  EXPECT_EQ(differ, a.size());
}

TEST(SupportProfileField, AFieldWithStartAndEndTouchesOnlyItsSleepers) {
  Config config = track_config(201, 0.5);  // 0 to 100 m
  SupportFieldParams f = field("field.1", FieldDistribution::Lognormal, 0.3, 4);
  f.start = 20.0;
  f.end = 40.0;
  config.fields.push_back(f);
  const SupportProfile profile(config);
  const std::vector<double> v = column(profile, SupportKey::BallastStiffness);
  ASSERT_EQ(v.size(), 201u);
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i < 40 || i > 80) {
      EXPECT_EQ(v[i], kUniformBallast) << "sleeper " << i;
    } else {
      EXPECT_NE(v[i], kUniformBallast) << "sleeper " << i;
    }
  }
  // The process runs over the field's sleepers only: g from the field's first sleeper.
  std::vector<double> at(41);
  for (std::size_t j = 0; j < at.size(); ++j) at[j] = 0.5 * static_cast<double>(40 + j);
  const std::vector<double> g = standard_gaussian_field(at, 3.0, 4);
  const double sigma = std::sqrt(std::log1p(0.09));
  const double mu = std::log(kUniformBallast) - 0.5 * sigma * sigma;
  for (std::size_t j = 0; j < at.size(); ++j)
    EXPECT_NEAR(v[40 + j], std::exp(mu + sigma * g[j]), 1e-12 * v[40 + j]) << "sleeper " << 40 + j;
}

TEST(SupportProfileField, AFieldBeyondTheTrackIsRefused) {
  Config config = track_config(101, 0.5);  // 0 to 50 m
  SupportFieldParams f = field("field.1", FieldDistribution::Lognormal, 0.3, 4);
  f.start = 60.0;
  f.end = 80.0;
  config.fields.push_back(f);
  try {
    const SupportProfile profile(config);
    FAIL() << "a field from 60 to 80 m on a 50 m track was accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.key(), HasSubstr("field.1"));
  }
}

TEST(SupportProfileField, AFieldMultipliesTheZonesValueByFOverTheUniformValue) {
  Config zoned = track_config(201, 0.5);
  zoned.zones.push_back(zone("zone.1", 20.0, 60.0, {{SupportKey::BallastStiffness, 140e6}}, 5.0, 5.0));
  Config fielded = track_config(201, 0.5);
  fielded.fields.push_back(field("field.1", FieldDistribution::Lognormal, 0.3, 3));
  Config both = zoned;
  both.fields = fielded.fields;
  const std::vector<double> z = column(SupportProfile(zoned), SupportKey::BallastStiffness);
  const std::vector<double> f = column(SupportProfile(fielded), SupportKey::BallastStiffness);  // = F
  const std::vector<double> v = column(SupportProfile(both), SupportKey::BallastStiffness);
  ASSERT_EQ(v.size(), 201u);
  for (std::size_t i = 0; i < v.size(); ++i)
    EXPECT_NEAR(v[i], z[i] * f[i] / kUniformBallast, 1e-14 * v[i]) << "sleeper " << i;
  // Outside the zone the value is the field's alone.
  EXPECT_NEAR(v[10], f[10], 1e-14 * f[10]);
}

TEST(SupportProfileField, EveryFieldOnAKeyMultipliesIt) {
  Config one = track_config(201, 0.5);
  one.fields.push_back(field("field.1", FieldDistribution::Lognormal, 0.3, 3));
  Config other = track_config(201, 0.5);
  other.fields.push_back(field("field.1", FieldDistribution::Normal, 0.1, 4));
  Config both = one;
  both.fields.push_back(other.fields.front());
  both.fields.back().name = "field.2";
  const std::vector<double> a = column(SupportProfile(one), SupportKey::BallastStiffness);
  const std::vector<double> b = column(SupportProfile(other), SupportKey::BallastStiffness);
  const std::vector<double> v = column(SupportProfile(both), SupportKey::BallastStiffness);
  ASSERT_EQ(v.size(), 201u);
  for (std::size_t i = 0; i < v.size(); ++i)
    EXPECT_NEAR(v[i], a[i] * b[i] / kUniformBallast, 1e-14 * v[i]) << "sleeper " << i;
}

TEST(SupportProfileField, AFieldOnAKeyWhoseUniformValueIsZeroOrWithANonPositiveMeanIsRefused) {
  Config config = track_config(101, 0.5);
  config.ballast.shear_stiffness = 0.0;
  config.fields.push_back(field("field.1", FieldDistribution::Lognormal, 0.3, 3));
  config.fields.front().key = SupportKey::BallastShearStiffness;
  try {
    const SupportProfile profile(config);
    FAIL() << "a field on ballast.shear_stiffness = 0 was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "field.1.key");
    EXPECT_THAT(e.what(), HasSubstr("ballast.shear_stiffness"));
  }
  config.fields.front().key = SupportKey::BallastStiffness;
  config.fields.front().mean = 0.0;
  try {
    const SupportProfile profile(config);
    FAIL() << "a field with mean 0 was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "field.1.mean");
  }
}

TEST(SupportProfileField, OnAnIrregularTrackEveryPairKeepsTheCorrelationOfItsDistance) {
  // 0.6 m bays for the first 60 000 m (100 000 bays), 0.3 m after: the field's process is
  // standard_gaussian_field at the sleepers' positions, whose lag-1 correlation is exp(-dx / L) per
  // pair, 0.819 in the 0.6 m bays and 0.905 in the 0.3 m bays.
  constexpr std::int64_t kSleepers = 200001;
  Config config = track_config(kSleepers, 0.6);
  config.zones.push_back(zone("zone.1", 60000.0 - 0.3, 1e9, {{SupportKey::SleeperSpacing, 0.3}}));
  config.fields.push_back(field("field.1", FieldDistribution::Normal, 0.1, 21, kLength));
  const SupportProfile profile(config);
  const std::vector<double>& x = profile.positions();
  ASSERT_EQ(x.size(), static_cast<std::size_t>(kSleepers));
  const std::vector<double> v = column(profile, SupportKey::BallastStiffness);
  // The process formula: F = mean (1 + cov g), g the sequence at these positions.
  const std::vector<double> g = standard_gaussian_field(x, kLength, 21);
  for (std::size_t i = 0; i < v.size(); ++i)
    ASSERT_NEAR(v[i], kUniformBallast * (1.0 + 0.1 * g[i]), 1e-12 * kUniformBallast) << "sleeper " << i;
  // The statistics: the sample lag-1 correlation of each kind of bay.
  for (const double dx : {0.6, 0.3}) {
    std::vector<double> a, b;
    for (std::size_t i = 0; i + 1 < x.size(); ++i) {
      if (std::abs(x[i + 1] - x[i] - dx) > 1e-6) continue;
      a.push_back(g[i]);
      b.push_back(g[i + 1]);
    }
    ASSERT_GT(a.size(), 90000u) << "bays of " << dx;
    const double ma = mean_of(a), mb = mean_of(b);
    double sab = 0.0, saa = 0.0, sbb = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) {
      sab += (a[i] - ma) * (b[i] - mb);
      saa += (a[i] - ma) * (a[i] - ma);
      sbb += (b[i] - mb) * (b[i] - mb);
    }
    const double r = std::exp(-dx / kLength);
    EXPECT_NEAR(sab / std::sqrt(saa * sbb), r, 5.0 * bartlett_se(static_cast<double>(a.size()), r, 1))
        << "bays of " << dx;  // +- 0.009 (0.6 m), +- 0.007 (0.3 m)
  }
}

TEST(SupportProfileField, ANormalFieldThatGoesNegativeIsRefusedNamingItsDistribution) {
  Config config = track_config(1000, kSpacing);
  config.fields.push_back(field("field.1", FieldDistribution::Lognormal, 0.2, 1));
  config.fields.push_back(field("field.2", FieldDistribution::Normal, 5.0, 2));
  config.fields.front().key = SupportKey::PadStiffness;
  try {
    const SupportProfile profile(config);
    FAIL() << "a normal field with cov 5 was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "field.2.distribution");
    EXPECT_THAT(e.what(), HasSubstr("field.2.distribution"));
    EXPECT_THAT(e.what(), HasSubstr("lognormal"));
  }
}

// ------------------------------------------------------------------------------------------------
// Memory

// A varying spacing holds its own column (/track/sleeper_spacing) and one x per 64 sleepers, from
// which every position is summed to the same bits as the whole sequence.
TEST(SupportProfileMemory, OneDoublePerSleeperForEachVariedKeyAndForThePositions) {
  Config config = track_config(1000, 0.6);
  config.zones.push_back(zone("zone.1", 100.0, 200.0,
                              {{SupportKey::PadStiffness, 500e6}, {SupportKey::BallastStiffness, 100e6}}));
  config.fields.push_back(field("field.1", FieldDistribution::Lognormal, 0.2, 1));
  config.fields.front().key = SupportKey::FormationStiffness;
  {
    const SupportProfile profile(config);
    EXPECT_EQ(profile.varied_keys().size(), 3u);
    EXPECT_EQ(profile.bytes(), 8u * 1000u * 3u);
  }
  config.zones.push_back(zone("zone.2", 300.0, 400.0, {{SupportKey::SleeperSpacing, 0.5}}));
  {
    const SupportProfile profile(config);
    EXPECT_EQ(profile.varied_keys().size(), 4u);
    EXPECT_EQ(profile.varied_keys().back(), SupportKey::SleeperSpacing);
    EXPECT_TRUE(profile.spaced());
    EXPECT_EQ(profile.bytes(), 8u * 1000u * 4u + 8u * 16u);  // 16 stored x: sleepers 0, 64, ..., 960
    const std::vector<double> x = sleeper_positions(config);
    for (std::int64_t i = 0; i < 1000; ++i)
      EXPECT_EQ(profile.position(i), x[static_cast<std::size_t>(i)]) << i;
    EXPECT_EQ(profile.positions(), x);
    for (const std::int64_t i : {0, 1, 63, 64, 65, 500, 501, 997, 998}) {
      const double at = x[static_cast<std::size_t>(i)];
      EXPECT_EQ(profile.bay_holding(at), i) << i;
      EXPECT_EQ(profile.bay_holding(std::nextafter(at, 1e9)), i) << i;
    }
    EXPECT_EQ(profile.bay_holding(x.back()), 998);  // the last bay
    EXPECT_EQ(profile.bay_holding(-1.0), 0);
    // The bay after each sleeper; the last sleeper's is the bay before it.
    EXPECT_EQ(profile.value(SupportKey::SleeperSpacing, 0), 0.6);
    EXPECT_EQ(profile.value(SupportKey::SleeperSpacing, 999), profile.value(SupportKey::SleeperSpacing, 998));
    for (std::int64_t i = 0; i + 1 < 1000; ++i) {
      const auto u = static_cast<std::size_t>(i);
      EXPECT_EQ(profile.positions()[u] + profile.value(SupportKey::SleeperSpacing, i),
                profile.positions()[u + 1]);
    }
    EXPECT_EQ(profile.value(SupportKey::SleeperSpacing, 510), 0.5);  // x = 305 m: the zone's value, exactly
  }
}

TEST(SupportProfileMemory, AUniformConfigHoldsNothing) {
  const Config config = track_config(1000, 0.6);
  const SupportProfile profile(config);
  EXPECT_TRUE(profile.uniform());
  EXPECT_FALSE(profile.spaced());
  EXPECT_TRUE(profile.varied_keys().empty());
  EXPECT_TRUE(profile.positions().empty());
  EXPECT_EQ(profile.bytes(), 0u);
  for (int k = 0; k < kSupportKeyCount; ++k) {
    const auto key = static_cast<SupportKey>(k);
    EXPECT_FALSE(profile.varies(key));
    EXPECT_EQ(profile.value(key, 500), uniform_support_value(config, key)) << support_key_name(key);
  }
  const SupportProfile empty;
  EXPECT_TRUE(empty.uniform());
  EXPECT_EQ(empty.bytes(), 0u);
}

// ------------------------------------------------------------------------------------------------
// Key names

TEST(SupportKeys, NamesUnitsAndLookUpRoundTrip) {
  for (int k = 0; k < kSupportKeyCount; ++k) {
    const auto key = static_cast<SupportKey>(k);
    SupportKey found = SupportKey::PadStiffness;
    ASSERT_TRUE(support_key_from_name(support_key_name(key), found)) << support_key_name(key);
    EXPECT_EQ(found, key);
  }
  SupportKey found = SupportKey::PadStiffness;
  EXPECT_TRUE(support_key_from_name("track.sleeper_spacing", found));
  EXPECT_EQ(found, SupportKey::SleeperSpacing);
  EXPECT_FALSE(support_key_from_name("ballast.stifness", found));
  EXPECT_STREQ(support_key_unit(SupportKey::PadStiffness), "N/m");
  EXPECT_STREQ(support_key_unit(SupportKey::BallastDamping), "N s/m");
  EXPECT_STREQ(support_key_unit(SupportKey::SleeperMass), "kg");
  EXPECT_STREQ(support_key_unit(SupportKey::SleeperSpacing), "m");
}

}  // namespace
}  // namespace dati::model
