// Rail-surface shapes (model/rail_irregularities.hpp): dipped joint by angle, bad weld,
// rail-joint step, corrugation, tabulated profile. Each shape: its elevation at chosen points against
// the closed form, slope() against a central difference of elevation(), continuity of r (and r' where
// the shape promises it), the support interval, and every constructor error naming key and value.
#include "model/rail_irregularities.hpp"

#include "model/contact.hpp"
#include "model/input_error.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <numbers>
#include <string>

namespace dati::model {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr double kPi = std::numbers::pi;

/// slope() against the central difference (r(x+h) - r(x-h)) / 2h at n points of [a, b] that avoid the
/// listed kinks by more than h. The difference's error is h^2/6 max|r'''| (truncation) plus
/// 2 eps max|r| / (2h) (round-off); the caller gives the bound.
void expect_slope_matches_difference(const Irregularity& irr, double a, double b, int n, double h,
                                     double bound, const std::vector<double>& kinks = {}) {
  for (int i = 0; i <= n; ++i) {
    const double x = a + (b - a) * (i + 0.37) / (n + 1);  // off the special points
    bool near_kink = false;
    for (double k : kinks) near_kink = near_kink || std::abs(x - k) < 2 * h;
    if (near_kink) continue;
    const double difference = (irr.elevation(x + h) - irr.elevation(x - h)) / (2 * h);
    ASSERT_TRUE(irr.slope(x).has_value());
    EXPECT_NEAR(*irr.slope(x), difference, bound) << "x = " << x;
  }
}

/// |f(x0 + e) - f(x0 - e)| <= bound: continuity at x0 of r (or of the slope).
void expect_continuous(const std::function<double(double)>& f, double x0, double e, double bound) {
  EXPECT_NEAR(f(x0 + e), f(x0 - e), bound) << "at x0 = " << x0;
}

// Elevations are a few arithmetic operations on depths of ~1e-3 m after the subtraction x - start
// (x ~ 10 m, ulp 2e-15 m, relative to lengths ~0.5 m: ~4e-15 of the depth): 1e-16 m absolute covers
// them with margin at these depths.
constexpr double kTol = 1e-16;

// --------------------------------------------------------------------------------------------------
TEST(DippedJoint, VDepthFollowsFromTheTotalAngle) {
  // 2 alpha = 0.01 rad over 1.2 m: each arm falls at tan(0.005) for 0.6 m, depth = 0.6 tan(0.005) = 3.0 mm.
  const double total_angle = 0.01, length = 1.2, start = 10.0;
  const DippedJointIrregularity joint(start, length, total_angle, RampShape::Linear, "irregularity.1");
  const double depth = 0.5 * length * std::tan(0.5 * total_angle);
  EXPECT_NEAR(joint.depth(), depth, 1e-18);
  EXPECT_NEAR(joint.elevation(start + 0.6), depth, kTol);  // the bottom, at the joint
  EXPECT_NEAR(joint.elevation(start + 0.3), 0.5 * depth, kTol);
  EXPECT_EQ(joint.elevation(start - 0.1), 0.0);
  EXPECT_EQ(joint.elevation(start + length + 0.1), 0.0);
  // The arms' slopes are +-tan(alpha); their change at the joint is the total angle (small angles).
  // 1e-15: a division of ~5e-3 by 0.6 after the depth's own rounding, a few ulps of 5e-3.
  EXPECT_NEAR(*joint.slope(start + 0.2), std::tan(0.005), 1e-15);
  EXPECT_NEAR(*joint.slope(start + 0.9), -std::tan(0.005), 1e-15);
  EXPECT_EQ(joint.support_begin(), start);
  EXPECT_EQ(joint.support_end(), start + length);
  // r continuous everywhere (a V), at the ends and the bottom: jumps bounded by 2e |r'| = 1e-11 m.
  for (double x0 : {start, start + 0.6, start + length}) {
    expect_continuous([&](double x) { return joint.elevation(x); }, x0, 1e-9, 1e-11);
  }
  expect_slope_matches_difference(joint, start - 0.2, start + length + 0.2, 40, 1e-6, 1e-9,
                                  {start, start + 0.6, start + length});
}

TEST(DippedJoint, CosineDepthGivesTheMaximumSlopeTanAlpha) {
  const double total_angle = 0.02, length = 0.8, start = 3.0;
  const DippedJointIrregularity joint(start, length, total_angle, RampShape::Cosine);
  const double depth = length * std::tan(0.01) / kPi;
  EXPECT_NEAR(joint.depth(), depth, 1e-18);
  EXPECT_NEAR(joint.elevation(start + 0.4), depth, kTol);
  // Max slope at the quarter points: pi depth / length = tan(alpha); 1e-15 as for the V.
  EXPECT_NEAR(*joint.slope(start + 0.2), std::tan(0.01), 1e-15);
  EXPECT_NEAR(*joint.slope(start + 0.6), -std::tan(0.01), 1e-15);
  // r and r' continuous at the ends and the bottom: the jump of r' over 2e is <= 2e max|r''| =
  // 2e * 2 pi^2 depth / length^2 ~ 2e-9 * 0.16 = 3e-10.
  for (double x0 : {start, start + 0.4, start + length}) {
    expect_continuous([&](double x) { return joint.elevation(x); }, x0, 1e-9, 1e-12);
    expect_continuous([&](double x) { return *joint.slope(x); }, x0, 1e-9, 1e-9);
  }
  // Central difference h = 1e-5: truncation h^2/6 max|r'''| = 1.7e-11 * (2 pi/0.8)^3 * 2.5e-3/2 ~ 1e-11;
  // round-off 2.2e-16 * 2.5e-3 / 1e-5 ~ 6e-14.
  expect_slope_matches_difference(joint, start - 0.1, start + length + 0.1, 40, 1e-5, 1e-9);
}

TEST(DippedJoint, ErrorsNameKeyAndValue) {
  EXPECT_THAT([] { DippedJointIrregularity(0.0, 1.0, 0.0, RampShape::Linear, "irregularity.4"); },
              ThrowsMessage<std::invalid_argument>(
                  AllOf(HasSubstr("irregularity.4.angle = 0"), HasSubstr("(0, pi)"))));
  EXPECT_THAT([] { DippedJointIrregularity(0.0, 1.0, 4.0, RampShape::Linear, "irregularity.4"); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("irregularity.4.angle = 4")));
  EXPECT_THAT(
      [] { DippedJointIrregularity(0.0, -1.0, 0.01, RampShape::Cosine, "irregularity.4"); },
      ThrowsMessage<std::invalid_argument>(AllOf(HasSubstr("irregularity.4.length = -1"), HasSubstr("> 0"))));
  EXPECT_THAT([] { DippedJointIrregularity(std::numeric_limits<double>::quiet_NaN(), 1.0, 0.01); },
              ThrowsMessage<std::invalid_argument>(
                  AllOf(HasSubstr("dipped-joint.start = nan"), HasSubstr("finite"))));
}

// --------------------------------------------------------------------------------------------------
TEST(BadWeld, NegativeDepthIsABumpPositiveADip) {
  const BadWeldIrregularity bump(20.0, 0.2, -0.3e-3, "irregularity.2");
  const BadWeldIrregularity dip(20.0, 0.2, 0.3e-3);
  EXPECT_NEAR(bump.elevation(20.1), -0.3e-3, kTol);  // r < 0 raises the rail surface: a proud weld
  EXPECT_NEAR(dip.elevation(20.1), 0.3e-3, kTol);
  EXPECT_NEAR(dip.elevation(20.05), 0.15e-3, kTol);
  for (double x : {19.9, 20.0, 20.2, 20.3}) {
    EXPECT_NEAR(bump.elevation(x), 0.0, kTol);
    EXPECT_NEAR(*bump.slope(x), 0.0, 1e-13);  // slope pi depth/L sin(2 pi s): 0 at the ends
  }
  EXPECT_EQ(bump.support_begin(), 20.0);
  EXPECT_NEAR(bump.support_end(), 20.2, 4e-15);  // 20 + 0.2 rounded: one ulp of 20
  // C1 at both ends: r' jumps by <= 2e max|r''| = 2e-9 * 2 pi^2 * 3e-4 / 0.04 = 3e-10.
  for (double x0 : {20.0, 20.2}) expect_continuous([&](double x) { return *dip.slope(x); }, x0, 1e-9, 1e-9);
  // h = 1e-6: truncation 1.7e-13 * (2 pi / 0.2)^3 * 1.5e-4 ~ 8e-13; round-off 2.2e-16 * 3e-4 / 1e-6 ~ 7e-14.
  expect_slope_matches_difference(bump, 19.95, 20.25, 40, 1e-6, 1e-10);
}

TEST(BadWeld, ErrorsNameKeyAndValue) {
  EXPECT_THAT([] { BadWeldIrregularity(1.0, 0.0, 1e-4, "irregularity.7"); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("irregularity.7.length = 0")));
  EXPECT_THAT(
      [] { BadWeldIrregularity(1.0, 0.2, std::numeric_limits<double>::infinity(), "irregularity.7"); },
      ThrowsMessage<std::invalid_argument>(
          AllOf(HasSubstr("irregularity.7.depth = inf"), HasSubstr("finite"))));
}

// --------------------------------------------------------------------------------------------------
TEST(RailJointStep, LinearRampReachesTheHeightAndStaysThere) {
  const RailJointStepIrregularity step(5.0, 0.1, 0.5e-3, RampShape::Linear, "irregularity.3");
  EXPECT_EQ(step.elevation(4.9), 0.0);
  EXPECT_EQ(step.elevation(5.0), 0.0);
  EXPECT_NEAR(step.elevation(5.05), 0.25e-3, kTol);
  EXPECT_NEAR(step.elevation(5.1), 0.5e-3, kTol);  // (5.1 - 5) / 0.1 = 1 - 4e-15: still on the ramp
  EXPECT_EQ(step.elevation(1e4), 0.5e-3);          // h > 0: the surface stays stepped down for good
  EXPECT_NEAR(*step.slope(5.03), 0.5e-3 / 0.1, 1e-15);
  EXPECT_EQ(*step.slope(5.2), 0.0);
  EXPECT_EQ(step.support_begin(), 5.0);
  EXPECT_EQ(step.support_end(), std::numeric_limits<double>::infinity());
  for (double x0 : {5.0, 5.1})
    expect_continuous([&](double x) { return step.elevation(x); }, x0, 1e-9, 1e-11);
  // The profile sums an unbounded support like any other section.
  IrregularityProfile profile;
  profile.add(std::make_unique<RailJointStepIrregularity>(step));
  EXPECT_EQ(profile.elevation(50.0), 0.5e-3);
}

TEST(RailJointStep, CosineRampIsSlopeContinuousAndStepsUpForNegativeHeight) {
  const RailJointStepIrregularity step(2.0, 0.2, -0.4e-3, RampShape::Cosine);
  EXPECT_NEAR(step.elevation(2.1), -0.2e-3, kTol);
  EXPECT_EQ(step.elevation(3.0), -0.4e-3);  // h < 0: the rail beyond is higher (a step up)
  // Max slope pi h / 2L in the middle of the ramp (1e-15: a few ulps of 3e-3).
  EXPECT_NEAR(*step.slope(2.1), -0.4e-3 * kPi / 0.4, 1e-15);
  // r' continuous at both ends of the ramp: jump <= 2e max|r''| = 2e-9 * pi^2 * 2e-4 / 0.04 ~ 1e-10.
  for (double x0 : {2.0, 2.2}) expect_continuous([&](double x) { return *step.slope(x); }, x0, 1e-9, 1e-9);
  // h = 1e-6: truncation 1.7e-13 (pi/0.2)^3 2e-4 ~ 1e-13, round-off 2.2e-16 4e-4 / 1e-6 ~ 1e-13.
  expect_slope_matches_difference(step, 1.9, 2.3, 40, 1e-6, 1e-10);
}

TEST(RailJointStep, ErrorsNameKeyAndValue) {
  EXPECT_THAT(
      [] { RailJointStepIrregularity(0.0, 0.0, 1e-3, RampShape::Linear, "irregularity.5"); },
      ThrowsMessage<std::invalid_argument>(AllOf(HasSubstr("irregularity.5.length = 0"), HasSubstr("ramp"))));
  EXPECT_THAT(
      [] {
        RailJointStepIrregularity(0.0, 0.1, std::numeric_limits<double>::quiet_NaN(), RampShape::Linear,
                                  "irregularity.5");
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("irregularity.5.depth = nan")));
  EXPECT_THAT([] { parse_ramp_shape("smooth", "irregularity.5"); },
              ThrowsMessage<std::invalid_argument>(
                  AllOf(HasSubstr("irregularity.5.shape = smooth"), HasSubstr("linear | cosine"))));
  EXPECT_EQ(parse_ramp_shape("cosine", "x"), RampShape::Cosine);
}

// --------------------------------------------------------------------------------------------------
TEST(Corrugation, SineBetweenTheTapersZeroOutside) {
  // 50 mm wavelength, 20 um amplitude over [10, 12] m with the default taper (one wavelength).
  const double start = 10.0, end = 12.0, wavelength = 0.05, amplitude = 20e-6;
  const CorrugationIrregularity c(start, end, wavelength, amplitude, std::nullopt, "irregularity.6");
  EXPECT_EQ(c.taper(), wavelength);
  EXPECT_EQ(c.support_begin(), start);
  EXPECT_EQ(c.support_end(), end);
  for (double x : {10.3, 10.5125, 11.0, 11.9}) {
    // 1e-17 m: the phase 2 pi (x - start)/lambda ~ 250 rad carries ~250 ulp(1) = 6e-14 rad of rounding,
    // times the amplitude 2e-5: 1e-18 m.
    EXPECT_NEAR(c.elevation(x), amplitude * std::sin(2 * kPi * (x - start) / wavelength), 1e-17) << x;
  }
  EXPECT_EQ(c.elevation(9.99), 0.0);
  EXPECT_EQ(c.elevation(12.01), 0.0);
  // Inside the start taper at half its length: w = 1/2.
  EXPECT_NEAR(c.elevation(10.025), 0.5 * amplitude * std::sin(kPi), 1e-17);
  EXPECT_NEAR(c.elevation(10.0125), 0.5 * (1 - std::cos(kPi / 4)) * amplitude, 1e-17);
}

TEST(Corrugation, ElevationAndSlopeAreContinuous) {
  const double start = 0.0, end = 1.0, wavelength = 0.06, amplitude = 30e-6, taper = 0.1;
  const CorrugationIrregularity c(start, end, wavelength, amplitude, taper);
  // At start, end and both taper junctions: r jumps <= 2e max|r'| = 2e-9 * 2 pi A / lambda ~ 6e-12,
  // r' jumps <= 2e max|r''| = 2e-9 * (2 pi / lambda)^2 A ~ 7e-10.
  for (double x0 : {start, start + taper, end - taper, end}) {
    expect_continuous([&](double x) { return c.elevation(x); }, x0, 1e-9, 1e-11);
    expect_continuous([&](double x) { return *c.slope(x); }, x0, 1e-9, 1e-9);
  }
  EXPECT_NEAR(*c.slope(start), 0.0, 1e-15);
  EXPECT_NEAR(*c.slope(end), 0.0, 1e-12);
  // h = 1e-7: truncation 1.7e-15 (2 pi/0.06)^3 3e-5 ~ 6e-14; round-off 2.2e-16 3e-5 / 1e-7 ~ 7e-14.
  expect_slope_matches_difference(c, -0.05, 1.05, 200, 1e-7, 1e-9);
}

TEST(Corrugation, ErrorsNameKeyAndValue) {
  EXPECT_THAT(
      [] { CorrugationIrregularity(0.0, std::nullopt, 0.05, 1e-5, std::nullopt, "irregularity.8"); },
      ThrowsMessage<std::invalid_argument>(AllOf(HasSubstr("irregularity.8.end"), HasSubstr("not given"))));
  EXPECT_THAT([] { CorrugationIrregularity(2.0, 1.0, 0.05, 1e-5, std::nullopt, "irregularity.8"); },
              ThrowsMessage<std::invalid_argument>(
                  AllOf(HasSubstr("irregularity.8.end = 1"), HasSubstr("> start = 2"))));
  EXPECT_THAT([] { CorrugationIrregularity(0.0, 1.0, -0.05, 1e-5, std::nullopt, "irregularity.8"); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("irregularity.8.wavelength = -0.05")));
  EXPECT_THAT([] { CorrugationIrregularity(0.0, 1.0, 0.05, 1e-5, 0.6, "irregularity.8"); },
              ThrowsMessage<std::invalid_argument>(
                  AllOf(HasSubstr("irregularity.8.taper = 0.6"), HasSubstr("(end - start)/2 = 0.5"))));
  EXPECT_THAT([] { CorrugationIrregularity(0.0, 1.0, 0.05, 1e-5, 0.0, "irregularity.8"); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("irregularity.8.taper = 0")));
  EXPECT_THAT(
      [] {
        CorrugationIrregularity(0.0, 1.0, 0.05, std::numeric_limits<double>::infinity(), 0.1,
                                "irregularity.8");
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("irregularity.8.amplitude = inf")));
  // A default taper longer than half the stretch is shortened to it, not an error.
  EXPECT_EQ(CorrugationIrregularity(0.0, 0.08, 0.05, 1e-5).taper(), 0.04);
}

// --------------------------------------------------------------------------------------------------
TEST(Tabulated, InterpolatesLinearlyAndIsZeroOutside) {
  const TabulatedIrregularity t({1.0, 1.5, 2.5, 3.0}, {0.0, 1e-3, -1e-3, 0.0}, "irregularity.9.file",
                                "far.csv");
  EXPECT_EQ(t.size(), 4u);
  EXPECT_EQ(t.support_begin(), 1.0);
  EXPECT_EQ(t.support_end(), 3.0);
  EXPECT_EQ(t.elevation(0.5), 0.0);
  EXPECT_EQ(t.elevation(3.5), 0.0);
  EXPECT_EQ(t.elevation(1.5), 1e-3);  // at a point: its value
  EXPECT_EQ(t.elevation(3.0), 0.0);
  EXPECT_NEAR(t.elevation(1.25), 0.5e-3, kTol);
  EXPECT_NEAR(t.elevation(2.0), 0.0, kTol);
  EXPECT_NEAR(t.elevation(2.75), -0.5e-3, kTol);
  // Slope: the segment's (at a point, the right-hand segment's; at the last point the last one's).
  EXPECT_NEAR(*t.slope(1.2), 2e-3, 1e-18);
  EXPECT_NEAR(*t.slope(1.5), -2e-3, 1e-18);
  EXPECT_NEAR(*t.slope(3.0), 2e-3, 1e-18);
  EXPECT_EQ(*t.slope(4.0), 0.0);
  // h = 1e-6, a piecewise-linear function: the difference is exact up to round-off 2.2e-16 1e-3/1e-6.
  expect_slope_matches_difference(t, 0.8, 3.2, 60, 1e-6, 1e-9, {1.0, 1.5, 2.5, 3.0});
}

TEST(Tabulated, ErrorsNameThePointAndTheValues) {
  EXPECT_THAT([] { TabulatedIrregularity({1.0}, {0.0}, "irregularity.9.file", "far.csv"); },
              ThrowsMessage<std::invalid_argument>(
                  AllOf(HasSubstr("irregularity.9"), HasSubstr("1 point"), HasSubstr("at least 2"))));
  EXPECT_THAT(
      [] {
        TabulatedIrregularity({1.0, 2.0}, {0.0}, "irregularity.9.file", "far.csv");
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("2 x values but 1 r values")));
  EXPECT_THAT(
      [] {
        TabulatedIrregularity({1.0, 2.0, 1.5}, {0.0, 0.0, 0.0}, "irregularity.9.file", "far.csv");
      },
      ThrowsMessage<std::invalid_argument>(AllOf(HasSubstr("irregularity.9.file = far.csv: point 2"),
                                                 HasSubstr("x = 1.5 is not greater than x = 2 of point 1"),
                                                 HasSubstr("unsorted"))));
  EXPECT_THAT(
      [] {
        TabulatedIrregularity({1.0, 2.0, 2.0}, {0.0, 0.0, 0.0}, "irregularity.9.file", "far.csv");
      },
      ThrowsMessage<std::invalid_argument>(
          AllOf(HasSubstr("point 2"), HasSubstr("x = 2"), HasSubstr("duplicate"))));
  EXPECT_THAT(
      [] {
        TabulatedIrregularity({1.0, std::numeric_limits<double>::quiet_NaN()}, {0.0, 0.0});
      },
      ThrowsMessage<std::invalid_argument>(
          AllOf(HasSubstr("measured: point 1"), HasSubstr("x = nan"), HasSubstr("not finite"))));
  EXPECT_THAT(
      [] {
        TabulatedIrregularity({1.0, 2.0}, {0.0, std::numeric_limits<double>::infinity()});
      },
      ThrowsMessage<std::invalid_argument>(AllOf(HasSubstr("point 1"), HasSubstr("r = inf"))));
  // The error names the key that gave the table, for io/ to report against its line.
  try {
    TabulatedIrregularity({1.0}, {0.0}, "irregularity.9.file", "far.csv");
    ADD_FAILURE() << "a one-point table was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "irregularity.9.file");
    EXPECT_EQ(e.value(), "far.csv");
    EXPECT_THAT(e.allowed(), HasSubstr("at least 2 points"));
  }
}

// --------------------------------------------------------------------------------------------------
// The dipped joint in Jenkins' own P2 model (Jenkins et al. 1974; docs/validation.md): an
// unsprung mass m_u carrying the static load P0, on a Hertz contact, on a track mass m_t with spring
// k_t and damper C_t to ground, running at v over the V of angle 2 alpha. Jenkins' closed form for the
// low-frequency force peak after the joint is
//   P2 - P0 = 2 alpha v sqrt(m_u/(m_u+m_t)) [1 - C_t pi / (4 sqrt(k_t (m_u+m_t)))] sqrt(k_t m_u).
// The full-track version of this comparison belongs with the dynamic run; this one checks the joint's
// angle-to-geometry relation through the dynamics it is meant to excite.
namespace jenkins {

struct Result {
  double p2;  ///< peak contact force after the joint, averaged over one Hertz period (the P1 ripple), N
  double p1;  ///< raw peak, N
};

// Network Rail's P2 constants per wheel (113A rail, concrete sleepers) and the ICE2 wheel of the paper.
constexpr double kUnsprung = 1100.0, kTrackMass = 245.0, kTrackStiffness = 150e6, kTrackDamping = 55.4e3;
constexpr double kLoad = 97.85e3;

double closed_form(double total_angle, double speed) {
  const double m = kUnsprung + kTrackMass;
  return total_angle * speed * std::sqrt(kUnsprung / m) *
         (1 - kTrackDamping * kPi / (4 * std::sqrt(kTrackStiffness * m))) *
         std::sqrt(kTrackStiffness * kUnsprung);
}

/// RK4 with dt = 1e-6 s (omega dt = 2.6e-3 for the 420 Hz Hertz mode: per-step error ~ (omega dt)^5/120,
/// negligible), starting 0.1 m before the joint in the steady state of the down arm (the wheel descends
/// at v tan(alpha), forces static), so that the joint's slope change is the only excitation.
Result run(double total_angle, double speed) {
  const double length = 2.0, start = 0.0, joint = 1.0;
  const DippedJointIrregularity dip(start, length, total_angle, RampShape::Linear);
  const ContactLaw law(ContactModel::Hertz, zhai_hertz_coefficient(0.46));
  using State = std::array<double, 4>;  // z_u, v_u, z_t, v_t (down positive)
  const double x0 = joint - 0.1;
  State y{kLoad / kTrackStiffness + law.compression(kLoad) + dip.elevation(x0),
          speed * std::tan(0.5 * total_angle), kLoad / kTrackStiffness, 0.0};
  const auto force = [&](double t, const State& s) {
    return law.force(s[0] - s[2] - dip.elevation(x0 + speed * t));
  };
  const auto rate = [&](double t, const State& s) {
    const double f = force(t, s);
    return State{s[1], (kLoad - f) / kUnsprung, s[3],
                 (f - kTrackStiffness * s[2] - kTrackDamping * s[3]) / kTrackMass};
  };
  const double dt = 1e-6;
  const double hertz_period =
      2 * kPi / std::sqrt(law.stiffness(law.compression(kLoad)) * (1 / kUnsprung + 1 / kTrackMass));
  const auto window = static_cast<std::size_t>(hertz_period / dt);
  const auto steps = static_cast<std::size_t>((0.1 / speed + 0.03) / dt);
  std::vector<double> history(steps);
  double t = 0.0;
  for (std::size_t i = 0; i < steps; ++i) {
    history[i] = force(t, y);
    const State k1 = rate(t, y);
    State a;
    for (int j = 0; j < 4; ++j) a[j] = y[j] + 0.5 * dt * k1[j];
    const State k2 = rate(t + 0.5 * dt, a);
    for (int j = 0; j < 4; ++j) a[j] = y[j] + 0.5 * dt * k2[j];
    const State k3 = rate(t + 0.5 * dt, a);
    for (int j = 0; j < 4; ++j) a[j] = y[j] + dt * k3[j];
    const State k4 = rate(t + dt, a);
    for (int j = 0; j < 4; ++j) y[j] += dt / 6 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]);
    t += dt;
  }
  Result result{0.0, 0.0};
  double sum = 0.0;
  for (std::size_t i = 0; i < steps; ++i) {
    result.p1 = std::max(result.p1, history[i]);
    sum += history[i];
    if (i >= window) sum -= history[i - window];
    if (i + 1 >= window) result.p2 = std::max(result.p2, sum / static_cast<double>(window));
  }
  return result;
}

}  // namespace jenkins

// Before the joint the force is static; the joint's slope change 2 alpha at speed v gives a vertical
// velocity step 2 alpha v. The simulated P2 - P0 against Jenkins: his form takes the contact as rigid
// and the damping to first order, and the one-Hertz-period average that removes the P1 ripple also
// lowers the 53 Hz P2 wave by 2.7 % (sinc); measured ratios 0.87-0.91 (rising with 2 alpha v as the
// Hertz contact stiffens), so [0.8, 1.05] is the bound. The force depends on 2 alpha v only (the same
// product, different angle and speed: the same response to 1e-4), and grows with it near-linearly.
TEST(DippedJoint, JenkinsP2TrendInTheLumpedModel) {
  double previous_ratio = 0.0;
  for (const double speed : {10.0, 20.0, 40.0}) {
    const double angle = 0.005;
    const jenkins::Result r = jenkins::run(angle, speed);
    const double ratio = (r.p2 - jenkins::kLoad) / jenkins::closed_form(angle, speed);
    std::printf(
        "[ info ] 2 alpha = %.3f rad, v = %.0f m/s: P2 - P0 = %.1f kN, Jenkins %.1f kN, ratio %.3f (P1 - P0 "
        "%.1f kN)\n",
        angle, speed, (r.p2 - jenkins::kLoad) / 1e3, jenkins::closed_form(angle, speed) / 1e3, ratio,
        (r.p1 - jenkins::kLoad) / 1e3);
    EXPECT_GT(ratio, 0.8);
    EXPECT_LT(ratio, 1.05);
    EXPECT_GT(ratio, previous_ratio);  // near-linear, slightly stiffening
    previous_ratio = ratio;
  }
  const jenkins::Result a = jenkins::run(0.005, 20.0), b = jenkins::run(0.01, 10.0);
  EXPECT_NEAR(a.p2 / b.p2, 1.0, 1e-4);
}

}  // namespace
}  // namespace dati::model
