// The input rules of model/input_rules.hpp at their boundaries (just inside accepted, just outside
// refused), the typed error's key, value and text, and the model functions that apply each rule
// (Track, rayleigh_from_ratios, train_wheels, make_train, train_motion).
#include "model/input_rules.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "model/input_error.hpp"
#include "model/track.hpp"
#include "model/train.hpp"
#include "model/vehicle.hpp"

namespace dati::model {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;
using ::testing::ThrowsMessage;

constexpr double kInf = std::numeric_limits<double>::infinity();

double below(double x) {
  return std::nextafter(x, -kInf);
}
double above(double x) {
  return std::nextafter(x, kInf);
}

/// The error `run` throws (fails the test when it throws none).
template <class F>
InputError error_of(F&& run) {
  try {
    run();
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError thrown";
  return InputError("", "", "");
}

TEST(InputError, WhatIsKeyValueAllowedAndTheAccessorsKeepThem) {
  const InputError e("track.sleepers", "2", "must be at least 3");
  EXPECT_STREQ(e.what(), "track.sleepers = 2: must be at least 3");
  EXPECT_EQ(e.key(), "track.sleepers");
  EXPECT_EQ(e.value(), "2");
  EXPECT_EQ(e.allowed(), "must be at least 3");
  const InputError whole("", "", "the static track would be singular");
  EXPECT_STREQ(whole.what(), "the static track would be singular");
  EXPECT_EQ(whole.key(), "");
  const InputError worded("sleeper.heights", "3 values", "give none or one per element",
                          "sleeper.heights has 3 values: give none or one per element");
  EXPECT_STREQ(worded.what(), "sleeper.heights has 3 values: give none or one per element");
  EXPECT_EQ(worded.key(), "sleeper.heights");
  // What io/ catches today: a std::invalid_argument.
  EXPECT_THAT([] { throw InputError("a.b", "1", "no"); },
              ThrowsMessage<std::invalid_argument>("a.b = 1: no"));
}

TEST(InputError, RealsShowAsTheInputFilesPrintThem) {
  EXPECT_EQ(shown_real(0.25), "0.25");
  EXPECT_EQ(shown_real(0.1 + 0.2), "0.30000000000000004");
  EXPECT_EQ(shown_real(1e-5), "1e-05");
  EXPECT_EQ(shown_reals({}), "");
  EXPECT_EQ(shown_reals({0.0, 2.5, 19}), "0, 2.5, 19");
  EXPECT_EQ(shown_default(0.1 + 0.2), "0.3");
}

// ---- Newmark stability: gamma >= 1/2, beta >= (1/2 + gamma)^2 / 4 with relative slack 1e-12.

TEST(NewmarkStability, GammaBelowOneHalfIsRefused) {
  EXPECT_NO_THROW(check_newmark_stability(0.25, 0.5));
  const InputError e = error_of([] { check_newmark_stability(0.25, below(0.5)); });
  EXPECT_EQ(e.key(), "time.newmark_gamma");
  EXPECT_THAT(e.what(), HasSubstr("expected a real number >= 0.5"));
}

TEST(NewmarkStability, BetaBoundHasARelativeSlackOf1e12) {
  const double gamma = 0.6;
  const double beta_min = 0.25 * (0.5 + gamma) * (0.5 + gamma);
  EXPECT_NO_THROW(check_newmark_stability(beta_min, gamma));
  EXPECT_NO_THROW(check_newmark_stability(beta_min * (1.0 - 0.5e-12), gamma));
  const InputError e = error_of([&] { check_newmark_stability(beta_min * (1.0 - 2e-12), gamma); });
  EXPECT_EQ(e.key(), "time.newmark_beta");
  EXPECT_EQ(e.value(), shown_real(beta_min * (1.0 - 2e-12)));
  EXPECT_EQ(e.allowed(), "expected >= (1/2 + newmark_gamma)^2 / 4 = " + shown_real(beta_min) +
                             " for unconditional stability (time.newmark_gamma = 0.6)");
}

// beta = gamma / 2 is stable but not unconditionally so with the largest dissipation; the rule the
// users see refuses it (beta 0.3 < 0.3025 for gamma 0.6), and it implies beta >= gamma / 2.
TEST(NewmarkStability, BetaOfHalfGammaIsRefusedAboveGammaOneHalf) {
  EXPECT_THAT([] { check_newmark_stability(0.3, 0.6); },
              ThrowsMessage<InputError>(
                  StartsWith("time.newmark_beta = 0.3: expected >= (1/2 + newmark_gamma)^2 / 4 = ")));
  for (const double gamma : {0.5, 0.55, 0.6, 0.75, 1.0, 2.0}) {
    const double beta_min = 0.25 * (0.5 + gamma) * (0.5 + gamma);
    EXPECT_GE(beta_min, 0.5 * gamma) << gamma;
  }
}

TEST(RhoInfinity, ClosedUnitInterval) {
  EXPECT_NO_THROW(check_rho_infinity(0.0));
  EXPECT_NO_THROW(check_rho_infinity(1.0));
  EXPECT_THAT([] { check_rho_infinity(above(1.0)); },
              ThrowsMessage<InputError>(StartsWith("time.rho_infinity = 1: must be in [0, 1]")));
  EXPECT_EQ(error_of([] { check_rho_infinity(below(0.0)); }).key(), "time.rho_infinity");
}

// ---- Rail Rayleigh damping: f2 > f1, zeta1 f1 / f2 <= zeta2 <= zeta1 f2 / f1 (dyadic values: exact).

TEST(RailDamping, NoDampingAcceptsAnyFrequencies) {
  EXPECT_NO_THROW(check_rail_damping(0.0, 100.0, 0.0, 100.0));
  EXPECT_NO_THROW(check_rail_damping(0.0, 400.0, 0.0, 100.0));
}

TEST(RailDamping, TheSecondFrequencyMustBeAboveTheFirst) {
  EXPECT_NO_THROW(check_rail_damping(0.25, 100.0, 0.25, above(100.0)));
  EXPECT_THAT([] { check_rail_damping(0.25, 100.0, 0.25, 100.0); },
              ThrowsMessage<InputError>(
                  "rail.damping_frequency_2 = 100: expected > rail.damping_frequency_1 = 100 (Hz)"));
  EXPECT_EQ(error_of([] { check_rail_damping(0.0, 400.0, 0.25, 100.0); }).key(), "rail.damping_frequency_2");
}

TEST(RailDamping, BothCoefficientsNonNegative) {
  // beta >= 0: zeta2 >= zeta1 f1 / f2 = 0.0625.
  EXPECT_NO_THROW(check_rail_damping(0.25, 100.0, 0.0625, 400.0));
  EXPECT_THAT(
      [] { check_rail_damping(0.25, 100.0, below(0.0625), 400.0); },
      ThrowsMessage<InputError>(AllOf(StartsWith("rail.damping_ratio_2 = 0.06249999999999999: "),
                                      HasSubstr("negative stiffness-proportional coefficient; expected >= "
                                                "damping_ratio_1 * damping_frequency_1 / "
                                                "damping_frequency_2 = 0.0625"))));
  // alpha >= 0: zeta2 <= zeta1 f2 / f1 = 1.
  EXPECT_NO_THROW(check_rail_damping(0.25, 100.0, 1.0, 400.0));
  EXPECT_THAT([] { check_rail_damping(0.25, 100.0, above(1.0), 400.0); },
              ThrowsMessage<InputError>(
                  HasSubstr("negative mass-proportional coefficient; expected <= "
                            "damping_ratio_1 * damping_frequency_2 / damping_frequency_1 = 1")));
}

TEST(RailDamping, RayleighFromRatiosAppliesTheRule) {
  const InputError e = error_of([] { rayleigh_from_ratios(0.25, 100.0, below(0.0625), 400.0); });
  EXPECT_EQ(e.key(), "rail.damping_ratio_2");
  EXPECT_EQ(error_of([] { rayleigh_from_ratios(0.02, 2000.0, 0.02, 100.0); }).key(),
            "rail.damping_frequency_2");
  const RayleighCoefficients r = rayleigh_from_ratios(0.25, 100.0, 0.25, 400.0);
  EXPECT_GT(r.alpha, 0.0);
  EXPECT_GT(r.beta, 0.0);
  // At the bounds the coefficients are 0, never negative (2 pi f rounds).
  for (const double f1 : {100.0, 110.0, 123.4, 700.0}) {
    const double f2 = 3.3 * f1;
    double lowest = 0.03 * f1 / f2, highest = 0.03 * f2 / f1;  // the bounds, to the ulp the rule accepts
    while (lowest * f2 < 0.03 * f1) lowest = above(lowest);
    while (0.03 * f2 < highest * f1) highest = below(highest);
    const RayleighCoefficients low = rayleigh_from_ratios(0.03, f1, lowest, f2);
    const RayleighCoefficients high = rayleigh_from_ratios(0.03, f1, highest, f2);
    EXPECT_GE(low.beta, 0.0) << f1;
    EXPECT_GE(high.alpha, 0.0) << f1;
  }
  Config config;
  config.rail.damping_ratio_1 = 0.02;
  config.rail.damping_ratio_2 = 0.5;  // rises faster than f from 100 to 2000 Hz: alpha < 0
  EXPECT_EQ(error_of([&] { Track track(config); }).key(), "rail.damping_ratio_2");
}

// ---- The track's size.

TEST(Sleepers, TheTrackNeedsThree) {
  EXPECT_EQ(kMinimumSleepers, 3);
  Config config;
  config.track.sleepers = 3;
  const Track track(config);
  EXPECT_EQ(track.middle_sleeper(), 1);  // a support with a bay on each side
  config.track.sleepers = 2;
  const InputError e = error_of([&] { Track two(config); });
  EXPECT_EQ(e.key(), "track.sleepers");
  EXPECT_EQ(e.value(), "2");
  EXPECT_THAT(e.what(), StartsWith("track.sleepers = 2: must be at least 3"));
}

// ---- The train.

VehicleParams moving_force(std::vector<double> loads, std::vector<double> offsets) {
  VehicleParams v;
  v.model = VehicleModel::MovingForce;
  v.wheel_loads = std::move(loads);
  v.wheel_offsets = std::move(offsets);
  return v;
}

TEST(WheelLists, MovingForceNeedsOneOffsetPerLoad) {
  EXPECT_NO_THROW(check_wheel_lists(moving_force({1e5}, {0.0})));
  EXPECT_THAT([] { check_wheel_lists(moving_force({}, {})); },
              ThrowsMessage<InputError>(
                  "vehicle.wheel_loads = : empty; vehicle.model = moving-force needs at least one load (N)"));
  EXPECT_THAT(
      [] {
        train_wheels(moving_force({1e5, 1e5}, {2.5}));
      },
      ThrowsMessage<InputError>("vehicle.wheel_offsets = 2.5: 1 offsets for 2 vehicle.wheel_loads; expected "
                                "one offset (m) per load"));
}

TEST(WheelLists, HalfCarTakesNoLists) {
  VehicleParams v;
  EXPECT_NO_THROW(check_wheel_lists(v));
  v.wheel_loads = {1e5, 2e5};
  EXPECT_THAT([&] { train_wheels(v); },
              ThrowsMessage<InputError>("vehicle.wheel_loads = 1e+05, 2e+05: only used with vehicle.model = "
                                        "moving-force; expected empty for half-car"));
  v.wheel_loads.clear();
  v.wheel_offsets = {0.0};
  EXPECT_EQ(error_of([&] { check_wheel_lists(v); }).key(), "vehicle.wheel_offsets");
}

TEST(VehicleGeometry, WheelbaseBelowBogieSpacing) {
  VehicleParams v;
  v.bogie_spacing = 3.0;
  v.wheelbase = below(3.0);
  EXPECT_NO_THROW(check_vehicle_geometry(v));
  v.wheelbase = 3.0;
  EXPECT_THAT([&] { make_train(v); },
              ThrowsMessage<InputError>(
                  "vehicle.wheelbase = 3: expected < vehicle.bogie_spacing = 3 (m): the bogies overlap"));
}

TEST(VehicleGeometry, LengthAboveBogieSpacingPlusWheelbaseForTrains) {
  VehicleParams v;
  v.bogie_spacing = 3.0;
  v.wheelbase = 1.5;
  v.length = 4.5;
  EXPECT_NO_THROW(make_train(v));  // one vehicle: its length is not used
  v.count = 2;
  EXPECT_THAT([&] { make_train(v); },
              ThrowsMessage<InputError>("vehicle.length = 4.5: expected > vehicle.bogie_spacing + "
                                        "vehicle.wheelbase = 4.5 (m): consecutive vehicles overlap"));
  v.length = above(4.5);
  EXPECT_NO_THROW(check_vehicle_geometry(v));
  EXPECT_EQ(make_train(v).wheels.size(), 8u);
}

Config short_track() {
  Config c;
  c.track.sleepers = 11;
  c.track.sleeper_spacing = 0.5;  // 5 m
  c.vehicle.bogie_spacing = 3.0;
  c.vehicle.wheelbase = 2.0;  // a 5 m vehicle
  c.vehicle.start_position = 5.0;
  c.vehicle.speed = 0.0;
  return c;
}

TEST(TrainOnTrack, TheTrainFitsTheTrack) {
  Config c = short_track();
  EXPECT_NO_THROW(check_train_fits_track(c));  // 5 m on 5 m
  c.track.sleeper_spacing = below(0.5);        // the track 1 ulp shorter than the train
  const InputError e = error_of([&] { train_motion(c, train_wheels(c.vehicle)); });
  EXPECT_EQ(e.key(), "track.sleepers");
  EXPECT_EQ(e.value(), "11");
  EXPECT_THAT(e.what(),
              HasSubstr("the train leaves the modelled track (vehicle.count = 1 vehicles are 5 m "
                        "long, the track spans 0 to 5 m); use track.sleepers >= 12 or fewer vehicles"));
  c.vehicle.model = VehicleModel::MovingForce;  // moving forces: the lists' offsets, not this rule
  EXPECT_NO_THROW(check_train_fits_track(c));
}

TEST(TrainOnTrack, TheStartKeepsTheLastWheelOnTheTrack) {
  Config c = short_track();
  const std::vector<Wheel> wheels = train_wheels(c.vehicle);
  EXPECT_EQ(wheels.back().offset, 5.0);
  EXPECT_NO_THROW(train_motion(c, wheels));
  c.vehicle.start_position = below(5.0);
  EXPECT_THAT(
      [&] { train_motion(c, wheels); },
      ThrowsMessage<InputError>(
          AllOf(StartsWith("vehicle.start_position = 4.999999999999999: puts the last wheel at x = "),
                HasSubstr(" m, behind the track (x >= 0); expected >= 5 (the train's length, m) or auto"))));
  c.vehicle.start_position.reset();
  EXPECT_NO_THROW(check_start_position(c.vehicle, 1e9));
}

// ---- The time-step count: floor(duration / step + 1e-9), 1 .. 2^53.

TEST(TimeSteps, CountAndBounds) {
  Config c;
  c.time.step = 1e-4;
  c.time.duration = 1e-3;
  TrainMotion motion{0.0, 10.0, 1e-3};
  EXPECT_EQ(time_step_count(c, motion), 10);
  motion.duration = c.time.duration = 1e-4;
  EXPECT_EQ(time_step_count(c, motion), 1);
  motion.duration = c.time.duration = 0.5e-4;
  EXPECT_THAT([&] { time_step_count(c, motion); },
              ThrowsMessage<InputError>("time.duration = 5e-05: shorter than one time.step = 1e-04 s: 0 time "
                                        "steps; expected >= time.step"));
  c.time.step = 0x1p-53;
  motion.duration = c.time.duration = 1.0;
  EXPECT_EQ(time_step_count(c, motion), std::int64_t{1} << 53);
  c.time.step = 0x1p-54;
  const InputError e = error_of([&] { time_step_count(c, motion); });
  EXPECT_EQ(e.key(), "time.step");
  EXPECT_THAT(e.what(), HasSubstr("= 1.8e+16 time steps: too many; at most 2^53 = 9007199254740992"));
}

TEST(TimeSteps, TheAutomaticDurationNeedsAMovingTrainThatStartsBeforeItsEnd) {
  Config c;  // time.duration = 0: automatic
  TrainMotion motion{0.0, 0.0, 0.0};
  c.vehicle.speed = 0.0;
  EXPECT_EQ(error_of([&] { time_step_count(c, motion); }).key(), "vehicle.speed");
  c.vehicle.speed = 10.0;
  motion.speed = 10.0;
  const InputError e = error_of([&] { time_step_count(c, motion); });
  EXPECT_EQ(e.key(), "vehicle.start_position");
  EXPECT_EQ(e.value(), "auto");
  EXPECT_THAT(e.what(), HasSubstr("0 time steps; expected a start before it, or set time.duration"));
}

// ---- The contact patch fits a rail element.

TEST(ContactPatch, NoLongerThanARailElement) {
  Config c;
  const Track track(c);
  const double le = track.element_length(0);
  c.contact.patch_length = le;
  EXPECT_EQ(contact_patch_half_length(c, track), 0.5 * le);
  c.contact.patch_length = above(le);
  const InputError given = error_of([&] { contact_patch_half_length(c, track); });
  EXPECT_EQ(given.key(), "contact.patch_length");
  EXPECT_THAT(given.what(),
              AllOf(StartsWith("contact.patch_length = 0.275 m exceeds the rail element length 0.275 m"),
                    Not(HasSubstr("(auto)"))));
  c.contact.patch_length.reset();
  c.track.elements_per_bay = 40;  // 13.75 mm elements, shorter than the 14.2 mm automatic patch
  const Track fine(c);
  const InputError automatic = error_of([&] { contact_patch_half_length(c, fine); });
  EXPECT_EQ(automatic.key(), "track.elements_per_bay");
  EXPECT_EQ(automatic.value(), "40");
  EXPECT_THAT(automatic.what(), AllOf(StartsWith("contact.patch_length = "), HasSubstr(" m (auto) exceeds")));
}

}  // namespace
}  // namespace dati::model
