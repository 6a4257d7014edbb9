// Wheel defects (model/wheel_defects.hpp): the new flat's depth and chord geometry, the rounded
// (haversine) flat, out-of-roundness, periodicity over a revolution, slopes, the per-wheel profile of a
// train, and every error naming key and value.
#include "model/wheel_defects.hpp"

#include "model/contact.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>
#include <string>

namespace dati::model {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr double kPi = std::numbers::pi;
constexpr double kRadius = 0.46;  // m, the paper's ICE2 wheel

// d = R - sqrt(R^2 - L^2/4) for a 50 mm flat on R = 0.46 m: 0.6795 mm (~ L^2/8R = 0.6793 mm).
// The plain formula loses digits to cancellation (R / d ~ 700 times eps: relative 1.5e-13); 1e-12
// relative covers it, the class's rationalised form being the more accurate one.
TEST(WheelFlat, NewFlatDepthFromTheChordFormula) {
  for (double length : {0.01, 0.05, 0.1, 0.3}) {
    const double plain = kRadius - std::sqrt(kRadius * kRadius - length * length / 4);
    EXPECT_NEAR(wheel_flat_depth(kRadius, length), plain, 1e-12 * plain) << length;
    const WheelDefect flat = WheelDefect::flat(WheelFlatShape::New, kRadius, length);
    EXPECT_NEAR(flat.depth(), plain, 1e-12 * plain);
    // The deepest point is the chord's middle, half the flat's arc after its leading edge.
    EXPECT_NEAR(flat.elevation(0.5 * flat.extent()), plain, 1e-12 * plain) << length;
  }
  // The series d = L^2/8R + L^4/128R^3 + L^6/1024R^5 + ...: the first two terms leave the third.
  const double l = 0.05;
  EXPECT_NEAR(wheel_flat_depth(kRadius, l),
              l * l / (8 * kRadius) + std::pow(l, 4) / (128 * std::pow(kRadius, 3)),
              2 * std::pow(l, 6) / (1024 * std::pow(kRadius, 5)));
}

// The new flat's profile is the chord: the running surface point at angle theta (from the flat's
// middle) sits at radius R - r_w(theta), and its distance from the centre measured perpendicular to
// the chord, (R - r_w) cos(theta), must be the chord's distance R cos(theta0) everywhere on the flat.
// 1e-15 m: a few roundings of ~0.46 m.
TEST(WheelFlat, NewFlatProfileIsTheChord) {
  const double length = 0.08;
  const WheelDefect flat = WheelDefect::flat(WheelFlatShape::New, kRadius, length);
  const double theta0 = std::asin(0.5 * length / kRadius);
  EXPECT_NEAR(flat.extent(), 2 * kRadius * theta0, 1e-16);
  for (int i = 0; i <= 20; ++i) {
    const double s = flat.extent() * i / 20.0;
    const double theta = s / kRadius - theta0;
    EXPECT_NEAR((kRadius - flat.elevation(s)) * std::cos(theta), kRadius * std::cos(theta0), 1e-15) << s;
  }
  // Zero off the flat, corners at its edges with the chord's slopes +-tan(theta0).
  EXPECT_EQ(flat.elevation(-0.01), 0.0);
  EXPECT_EQ(flat.elevation(flat.extent() + 0.01), 0.0);
  EXPECT_NEAR(flat.slope(1e-12), std::tan(theta0), 1e-10);
  EXPECT_NEAR(flat.slope(flat.extent() - 1e-12), -std::tan(theta0), 1e-10);
  // slope() against a central difference inside the flat (h = 1e-7: truncation h^2/6 |r'''| with
  // r''' ~ 3 theta0 / R^2 ~ 1e-1: 2e-16; round-off eps d / h ~ 2e-12).
  for (double s = 0.003; s < flat.extent() - 0.003; s += 0.0071) {
    EXPECT_NEAR(flat.slope(s), (flat.elevation(s + 1e-7) - flat.elevation(s - 1e-7)) / 2e-7, 1e-9) << s;
  }
}

TEST(WheelFlat, RepeatsEveryRevolution) {
  const WheelDefect flat = WheelDefect::flat(WheelFlatShape::New, kRadius, 0.06);
  const double c = 2 * kPi * kRadius;
  EXPECT_NEAR(flat.circumference(), c, 1e-15);
  for (double s : {0.0, 0.01, 0.03, 0.05, 0.5, 2.0}) {
    // s + n c rounds to a neighbouring double (ulp of 30 m is 4e-15 m); the profile's slope is < 0.07,
    // so the elevation may move by 0.07 * 4e-15 = 3e-16 m: 1e-15 bounds it.
    for (int n : {-3, -1, 1, 2, 10})
      EXPECT_NEAR(flat.elevation(s + n * c), flat.elevation(s), 1e-15) << s << " " << n;
  }
}

// Rounded flat: r_w = (d/2)(1 - cos(2 pi s / L)) over [0, L], d from the chord formula unless given.
TEST(WheelFlat, RoundedFlatIsAHaversineOverItsLength) {
  const double length = 0.1;
  const WheelDefect flat = WheelDefect::flat(WheelFlatShape::Rounded, kRadius, length);
  const double d = wheel_flat_depth(kRadius, length);
  EXPECT_EQ(flat.kind(), WheelDefect::Kind::RoundedFlat);
  EXPECT_EQ(flat.depth(), d);
  EXPECT_EQ(flat.extent(), length);
  // 1e-18 m: a few roundings of ~2.7e-3 m (ulp 4e-19).
  EXPECT_NEAR(flat.elevation(0.05), d, 1e-18);
  EXPECT_NEAR(flat.elevation(0.025), d / 2, 1e-18);
  EXPECT_NEAR(flat.elevation(0.075), d / 2, 1e-18);
  EXPECT_GT(flat.elevation(0.01), 0.0);  // r_w > 0: lowers the running surface (less compression)
  EXPECT_EQ(flat.elevation(0.1), 0.0);
  EXPECT_EQ(flat.elevation(0.2), 0.0);
  // Slope continuous: zero at both ends of the flat; at e = 1e-9 m inside, |r_w'| = pi d / L sin(2 pi e / L)
  // ~ 2 pi^2 d e / L^2 = 5.4e-9.
  EXPECT_NEAR(flat.slope(1e-9), 0.0, 6e-9);
  EXPECT_NEAR(flat.slope(length - 1e-9), 0.0, 6e-9);
  EXPECT_EQ(flat.slope(0.0), 0.0);
  EXPECT_NEAR(flat.slope(0.025), d * kPi / length, 1e-16);
  // Periodic, shape repeated exactly one circumference later (1e-15 as above).
  for (double s = 0.0; s < 0.1; s += 0.013)
    EXPECT_NEAR(flat.elevation(s + flat.circumference()), flat.elevation(s), 1e-15);
  // An explicit depth replaces the chord depth.
  EXPECT_EQ(WheelDefect::flat(WheelFlatShape::Rounded, kRadius, length, 1.5e-3).depth(), 1.5e-3);
}

TEST(OutOfRound, HarmonicOfOrderN) {
  const WheelDefect oor = WheelDefect::out_of_round(kRadius, 3, 0.1e-3, 0.4, "wheel_defect.2");
  const double c = 2 * kPi * kRadius;
  for (double s : {0.0, 0.2, 1.0, 2.5}) {
    EXPECT_NEAR(oor.elevation(s), 0.1e-3 * std::cos(3 * s / kRadius + 0.4), 1e-19);
    // Period c / 3: three waves per revolution (1e-17: the phase 3 s / R ~ 20 rad rounds at 4e-15 rad).
    EXPECT_NEAR(oor.elevation(s + c / 3), oor.elevation(s), 1e-17);
    EXPECT_NEAR(oor.slope(s), -0.1e-3 * 3 / kRadius * std::sin(3 * s / kRadius + 0.4), 1e-19);
  }
  EXPECT_EQ(oor.extent(), oor.circumference());
}

TEST(WheelDefectFactory, FromParameters) {
  WheelDefectParams params;
  params.name = "wheel_defect.1";
  params.length = 0.05;
  WheelDefect flat = make_wheel_defect(params, kRadius);
  EXPECT_EQ(flat.kind(), WheelDefect::Kind::NewFlat);
  EXPECT_EQ(flat.wheel_radius(), kRadius);  // [contact] wheel_radius by default
  params.wheel_radius = 0.43;
  params.shape = "rounded";
  flat = make_wheel_defect(params, kRadius);
  EXPECT_EQ(flat.kind(), WheelDefect::Kind::RoundedFlat);
  EXPECT_EQ(flat.wheel_radius(), 0.43);
  params.type = "out-of-round";
  params.order = 2;
  EXPECT_EQ(make_wheel_defect(params, kRadius).kind(), WheelDefect::Kind::OutOfRound);
}

TEST(WheelDefectFactory, ErrorsNameKeyAndValue) {
  WheelDefectParams p;
  p.name = "wheel_defect.3";
  const auto with = [&](const std::function<void(WheelDefectParams&)>& change) {
    WheelDefectParams q = p;
    change(q);
    return [q] { make_wheel_defect(q, kRadius); };
  };
  EXPECT_THAT(with([](auto& q) { q.type = "crack"; }),
              ThrowsMessage<std::invalid_argument>(
                  AllOf(HasSubstr("wheel_defect.3.type = crack"), HasSubstr("flat | out-of-round"))));
  EXPECT_THAT(with([](auto& q) { q.shape = "square"; }),
              ThrowsMessage<std::invalid_argument>(
                  AllOf(HasSubstr("wheel_defect.3.shape = square"), HasSubstr("new | rounded"))));
  EXPECT_THAT(with([](auto& q) { q.length = 0.0; }),
              ThrowsMessage<std::invalid_argument>(
                  AllOf(HasSubstr("wheel_defect.3.length = 0"), HasSubstr("2 R = 0.92"))));
  EXPECT_THAT(with([](auto& q) { q.length = 1.0; }),
              ThrowsMessage<std::invalid_argument>(HasSubstr("wheel_defect.3.length = 1")));
  EXPECT_THAT(with([](auto& q) { q.wheel_radius = -0.46; }),
              ThrowsMessage<std::invalid_argument>(HasSubstr("wheel_defect.3.wheel_radius = -0.46")));
  EXPECT_THAT(with([](auto& q) { q.depth = 1e-3; }),
              ThrowsMessage<std::invalid_argument>(
                  AllOf(HasSubstr("wheel_defect.3.depth = 0.001"), HasSubstr("shape = rounded"))));
  EXPECT_THAT(with([](auto& q) {
                q.shape = "rounded";
                q.depth = -1e-3;
              }),
              ThrowsMessage<std::invalid_argument>(
                  AllOf(HasSubstr("wheel_defect.3.depth = -0.001"), HasSubstr("> 0"))));
  EXPECT_THAT(
      with([](auto& q) {
        q.type = "out-of-round";
        q.order = 0;
      }),
      ThrowsMessage<std::invalid_argument>(AllOf(HasSubstr("wheel_defect.3.order = 0"), HasSubstr(">= 1"))));
  EXPECT_THAT(with([](auto& q) {
                q.type = "out-of-round";
                q.amplitude = -1e-4;
              }),
              ThrowsMessage<std::invalid_argument>(
                  AllOf(HasSubstr("wheel_defect.3.amplitude = -1e-04"), HasSubstr(">= 0"))));
}

// A train of 8 wheels; a flat on wheels 1 and 6 (numbers from 1) with its leading edge under the wheel
// at x = 10 m, and out-of-roundness on every wheel.
TEST(WheelDefectProfile, DefectsOnChosenWheelsAtTheirPositions) {
  WheelDefectParams flat;
  flat.name = "wheel_defect.1";
  flat.shape = "rounded";
  flat.length = 0.1;
  flat.position = 10.0;
  flat.wheels = {1, 6};
  WheelDefectParams oor;
  oor.name = "wheel_defect.2";
  oor.type = "out-of-round";
  oor.amplitude = 0.02e-3;
  const WheelDefectProfile profile = make_wheel_defect_profile({flat, oor}, 8, kRadius);
  EXPECT_FALSE(profile.empty());
  EXPECT_EQ(profile.defect_count(0), 2u);
  EXPECT_EQ(profile.defect_count(1), 1u);
  EXPECT_EQ(profile.defect_count(5), 2u);
  const WheelDefect haversine = WheelDefect::flat(WheelFlatShape::Rounded, kRadius, 0.1);
  const WheelDefect harmonic = WheelDefect::out_of_round(kRadius, 1, 0.02e-3, 0.0);
  for (double x : {9.0, 10.0, 10.05, 10.07, 10.0 + haversine.circumference() + 0.05}) {
    // rolled distance s = x - position; 1e-17 m covers the roundings of s at x ~ 13 m.
    EXPECT_NEAR(profile.elevation(0, x), haversine.elevation(x - 10.0) + harmonic.elevation(x), 1e-17) << x;
    EXPECT_NEAR(profile.elevation(1, x), harmonic.elevation(x), 1e-19) << x;
    EXPECT_NEAR(profile.slope(5, x), haversine.slope(x - 10.0) + harmonic.slope(x), 1e-15) << x;
  }
  EXPECT_NEAR(profile.elevation(0, 10.05) - harmonic.elevation(10.05), haversine.depth(), 1e-17);
  EXPECT_TRUE(WheelDefectProfile(4).empty());

  flat.wheels = {9};
  EXPECT_THAT([&] { make_wheel_defect_profile({flat}, 8, kRadius); },
              ThrowsMessage<std::invalid_argument>(
                  AllOf(HasSubstr("wheel_defect.1.wheels"), HasSubstr("wheel 9"), HasSubstr("1 .. 8"))));
  flat.wheels = {2, 2};
  EXPECT_THAT([&] { make_wheel_defect_profile({flat}, 8, kRadius); },
              ThrowsMessage<std::invalid_argument>(
                  AllOf(HasSubstr("wheel_defect.1.wheels"), HasSubstr("wheel 2"), HasSubstr("twice"))));
  flat.wheels = {};
  flat.position = std::nan("");
  EXPECT_THAT([&] { make_wheel_defect_profile({flat}, 8, kRadius); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("wheel_defect.1.position = nan")));
}

// --------------------------------------------------------------------------------------------------
// A flat's impact grows with speed in the low-speed range: the wheel of the lumped P2 model (unsprung
// mass 1100 kg with the static 97.85 kN, Hertz contact, track mass 245 kg on 150 MN/m and 55.4 kN s/m:
// Network Rail's per-wheel constants) rolls over a 50 mm flat from static equilibrium, contact
// compression delta = z_u - z_t - r_w(x - position). Below ~30 km/h the wheel drops into the flat
// faster the faster it rolls and strikes the rail harder (the full-track check is the dynamic run's;
// this one exercises the defect's shape and sign in the contact). RK4, dt = 1e-6 s (omega dt = 2.6e-3
// for the 420 Hz Hertz mode).
namespace lumped {

constexpr double kUnsprung = 1100.0, kTrackMass = 245.0, kTrackStiffness = 150e6, kTrackDamping = 55.4e3;
constexpr double kLoad = 97.85e3;

/// Peak contact force (N) while the flat passes and 30 ms after.
double peak_force(const WheelDefect& flat, double speed) {
  const ContactLaw law(ContactModel::Hertz, zhai_hertz_coefficient(kRadius));
  const double position = 0.05;         // m: the flat's leading edge meets the rail at x = 0.05
  using State = std::array<double, 4>;  // z_u, v_u, z_t, v_t (down positive)
  State y{kLoad / kTrackStiffness + law.compression(kLoad), 0.0, kLoad / kTrackStiffness, 0.0};
  const auto force = [&](double t, const State& s) {
    return law.force(s[0] - s[2] - flat.elevation(speed * t - position));
  };
  const auto rate = [&](double t, const State& s) {
    const double f = force(t, s);
    return State{s[1], (kLoad - f) / kUnsprung, s[3],
                 (f - kTrackStiffness * s[2] - kTrackDamping * s[3]) / kTrackMass};
  };
  const double dt = 1e-6;
  const auto steps = static_cast<std::size_t>(((position + flat.extent()) / speed + 0.03) / dt);
  double peak = 0.0, t = 0.0;
  for (std::size_t i = 0; i < steps; ++i) {
    peak = std::max(peak, force(t, y));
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
  return peak;
}

}  // namespace lumped

TEST(WheelFlat, ImpactGrowsWithSpeedAtLowSpeed) {
  for (const WheelFlatShape shape : {WheelFlatShape::New, WheelFlatShape::Rounded}) {
    const WheelDefect flat = WheelDefect::flat(shape, kRadius, 0.05);
    double previous = lumped::kLoad;                        // the static force: any flat must exceed it
    for (const double speed : {1.0, 2.0, 4.0, 6.0, 8.0}) {  // m/s: 3.6 .. 28.8 km/h
      const double peak = lumped::peak_force(flat, speed);
      std::printf("[ info ] %s flat 50 mm, %4.1f km/h: peak %.1f kN\n",
                  shape == WheelFlatShape::New ? "new" : "rounded", 3.6 * speed, peak / 1e3);
      EXPECT_GT(peak, previous) << speed;
      previous = peak;
    }
  }
}

}  // namespace
}  // namespace dati::model
