// Newmark's integrator on single-DOF oscillators: the period error and the absence of amplitude decay
// of the average-acceleration rule (docs/dynamics.md), second-order convergence, and the
// numerical damping of gamma > 1/2.
#include "solver/newmark.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include "model/input_error.hpp"
#include "model/input_rules.hpp"

namespace dati::solver {
namespace {

/// One oscillator m a + c v + k u = f(t), stepped with the class's own predictors and update.
struct Oscillator {
  double m = 1.0, c = 0.0, k = 1.0;
  double u = 0.0, v = 0.0, a = 0.0;

  void step(const Newmark& nm, double force_next) {
    double mass_pred = 0.0, damping_pred = 0.0;
    nm.predictors(1, &u, &v, &a, &mass_pred, &damping_pred);
    const double u_new = (force_next + m * mass_pred + c * damping_pred) / (k + nm.a0() * m + nm.a1() * c);
    nm.update(1, &u_new, &u, &v, &a);
  }
};

/// The one-step map of the undamped, unforced oscillator on (u, v) (the acceleration after a step is
/// always -omega^2 u, so (u, v) is the whole state). Columns: images of (1, 0) and (0, 1).
Eigen::Matrix2d one_step_map(const Newmark& nm, double omega) {
  Eigen::Matrix2d map;
  for (int column = 0; column < 2; ++column) {
    Oscillator o;
    o.k = omega * omega;
    o.u = column == 0 ? 1.0 : 0.0;
    o.v = column == 1 ? 1.0 : 0.0;
    o.a = -o.k * o.u;
    o.step(nm, 0.0);
    map(0, column) = o.u;
    map(1, column) = o.v;
  }
  return map;
}

// T_bar / T = Omega / (2 arctan(Omega / 2)), Omega = omega dt; VALIDATION §4 quotes 1.00083,
// 1.0205, 1.0784 (computed, printed to 6 / 5 / 5 digits: tolerance half a unit of the last digit).
TEST(Newmark, AverageAccelerationPeriodRatioAndNoAmplitudeDecay) {
  const double omega = 2.0 * std::numbers::pi * 10.0;  // 10 Hz
  const struct {
    double big_omega, quoted, quoted_tolerance;
  } cases[] = {{0.1, 1.00083, 5e-6}, {0.5, 1.0205, 5e-5}, {1.0, 1.0784, 5e-5}};
  for (const auto& c : cases) {
    const Newmark nm = Newmark::average_acceleration(c.big_omega / omega);
    const Eigen::EigenSolver<Eigen::Matrix2d> eigen(one_step_map(nm, omega));
    const std::complex<double> lambda = eigen.eigenvalues()[0];
    // No amplitude decay: |lambda| = 1 to round-off of the 2x2 map (a few epsilon).
    EXPECT_NEAR(std::abs(lambda), 1.0, 1e-14) << c.big_omega;
    const double ratio = c.big_omega / std::abs(std::arg(lambda));  // T_bar / T = omega / omega_bar
    EXPECT_NEAR(ratio, c.big_omega / (2.0 * std::atan(c.big_omega / 2.0)), 1e-12) << c.big_omega;
    EXPECT_NEAR(ratio, c.quoted, c.quoted_tolerance) << c.big_omega;
  }
}

// The discrete energy 1/2 m v^2 + 1/2 k u^2 of the undamped oscillator is an invariant of the rule:
// after 10^4 steps it may drift by round-off only (1e4 steps x a few epsilon: 1e-11 relative).
TEST(Newmark, AverageAccelerationConservesEnergy) {
  const Newmark nm = Newmark::average_acceleration(0.05);
  Oscillator o;
  o.k = 39.0;
  o.u = 0.01;
  o.v = 0.3;
  o.a = -o.k * o.u;
  const double e0 = 0.5 * o.m * o.v * o.v + 0.5 * o.k * o.u * o.u;
  for (int n = 0; n < 10000; ++n) o.step(nm, 0.0);
  EXPECT_NEAR(0.5 * o.m * o.v * o.v + 0.5 * o.k * o.u * o.u, e0, 1e-11 * e0);
}

// Second order: on a damped, harmonically forced oscillator the error at t = 1 s falls by ~4 when dt
// halves; require an observed order >= 1.9 (MFEM-style order test; the asymptotic range is reached
// at these dt since omega dt <= 0.2).
TEST(Newmark, SecondOrderConvergence) {
  const double m = 2.0, c = 0.8, k = 50.0, f0 = 3.0, w = 3.0;
  // Exact solution from rest: u = Re(h e^{iwt}) + e^{-zeta wn t} (A cos wd t + B sin wd t), with A, B
  // cancelling the particular part's initial displacement and velocity.
  const double wn = std::sqrt(k / m), zeta = c / (2.0 * std::sqrt(k * m)),
               wd = wn * std::sqrt(1 - zeta * zeta);
  const std::complex<double> h = f0 / std::complex<double>(k - m * w * w, c * w);
  const double particular_u0 = h.real(), particular_v0 = -w * h.imag();
  const double A = -particular_u0, B = (-particular_v0 + zeta * wn * A) / wd;
  const auto exact = [&](double t) {
    return (h * std::exp(std::complex<double>(0, w * t))).real() +
           std::exp(-zeta * wn * t) * (A * std::cos(wd * t) + B * std::sin(wd * t));
  };
  double previous_error = 0.0;
  for (int level = 0; level < 4; ++level) {
    const int steps = 40 << level;
    const double dt = 1.0 / steps;
    const Newmark nm = Newmark::average_acceleration(dt);
    Oscillator o;
    o.m = m;
    o.c = c;
    o.k = k;
    o.a = f0 / m;  // consistent: m a0 = f(0) - c v0 - k u0
    for (int n = 1; n <= steps; ++n) o.step(nm, f0 * std::cos(w * n * dt));
    const double error = std::abs(o.u - exact(1.0));
    if (level > 0) {
      EXPECT_GE(std::log2(previous_error / error), 1.9) << "dt = " << dt;
    }
    previous_error = error;
  }
}

// gamma > 1/2 (with beta = (gamma + 1/2)^2 / 4) damps high frequencies: |lambda| < 1.
TEST(Newmark, GammaAboveHalfDampsNumerically) {
  const double gamma = 0.6, beta = 0.25 * (gamma + 0.5) * (gamma + 0.5);
  const Newmark nm(0.01, beta, gamma);
  const Eigen::EigenSolver<Eigen::Matrix2d> eigen(one_step_map(nm, 100.0));
  EXPECT_LT(std::abs(eigen.eigenvalues()[0]), 0.99);
}

TEST(Newmark, ConstantsAndValidation) {
  const Newmark nm(1e-4, 0.25, 0.5);
  EXPECT_DOUBLE_EQ(nm.a0(), 4e8);
  EXPECT_DOUBLE_EQ(nm.a1(), 2e4);
  EXPECT_DOUBLE_EQ(nm.a2(), 4e4);
  EXPECT_DOUBLE_EQ(nm.a3(), 1.0);
  EXPECT_DOUBLE_EQ(nm.a4(), 1.0);
  EXPECT_DOUBLE_EQ(nm.a5(), 0.0);
  EXPECT_DOUBLE_EQ(nm.a6(), 0.5e-4);
  EXPECT_DOUBLE_EQ(nm.a7(), 0.5e-4);
  // Linear acceleration (beta = 1/6) is only conditionally stable: refused, naming the bound.
  EXPECT_THROW(Newmark(1e-3, 1.0 / 6.0, 0.5), model::InputError);
  try {
    Newmark(0.0);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("time.step = 0"), std::string::npos) << e.what();
  }
  EXPECT_THROW(Newmark(1e-4, 0.0, 0.5), std::invalid_argument);
  EXPECT_THROW(Newmark(1e-4, 0.25, -0.1), std::invalid_argument);
}

// The constructor refuses exactly what model::check_newmark_stability refuses, with its key: pairs
// on both sides of gamma = 1/2 and of beta = (1/2 + gamma)^2 / 4 (relative slack 1e-12), and
// beta = gamma / 2, stable but below the bound for gamma > 1/2.
TEST(Newmark, RefusesWhatTheStabilityRuleRefuses) {
  struct Pair {
    double beta, gamma;
  };
  std::vector<Pair> pairs = {{0.25, 0.5}, {0.25, std::nextafter(0.5, 0.0)}, {0.3, 0.6}, {1.0 / 6.0, 0.5}};
  for (const double gamma : {0.5, 0.6, 0.75, 1.0}) {
    const double beta_min = 0.25 * (0.5 + gamma) * (0.5 + gamma);
    for (const double factor : {1.0, 1.0 - 0.5e-12, 1.0 - 2e-12, 1.0 + 1e-12})
      pairs.push_back({beta_min * factor, gamma});
  }
  for (const Pair& p : pairs) {
    std::string rule, constructor;
    try {
      model::check_newmark_stability(p.beta, p.gamma);
    } catch (const model::InputError& e) {
      rule = e.key();
    }
    try {
      Newmark(1e-4, p.beta, p.gamma);
    } catch (const model::InputError& e) {
      constructor = e.key();
    }
    EXPECT_EQ(constructor, rule) << "beta = " << p.beta << ", gamma = " << p.gamma;
  }
  EXPECT_THAT([] { Newmark(1e-4, 0.3, 0.6); },
              ::testing::ThrowsMessage<model::InputError>(::testing::StartsWith(
                  "time.newmark_beta = 0.3: expected >= (1/2 + newmark_gamma)^2 / 4 = ")));
  EXPECT_THROW(Newmark(1e-4, 0.25, std::nextafter(0.5, 0.0)), model::InputError);
}

}  // namespace
}  // namespace dati::solver
