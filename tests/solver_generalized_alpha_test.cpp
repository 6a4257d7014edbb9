// Generalized-alpha (solver/time_integrator.hpp): second order on single oscillators and on a short
// run of the coupled train-track step, the average-acceleration rule for rho_infinity = 1, the
// spectral radius rho_infinity at omega dt -> infinity, and the paper's maxima against Newmark.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include <Eigen/Eigenvalues>

#include "model/input_error.hpp"
#include "model/input_rules.hpp"
#include "solver/band_solver.hpp"
#include "solver/dynamic_analysis.hpp"
#include "solver/time_integrator.hpp"
#include "solver_dynamic_testing.hpp"

namespace dati::solver {
namespace {

using testing::RecordingSink;

/// The state of a single oscillator m a + c v + k u = f(t).
struct Oscillator {
  double m = 1.0, c = 0.0, k = 1.0;
  double u = 0.0, v = 0.0, a = 0.0;
};

/// One step of `integrator` on the oscillator with loads f_n (at t_n) and f_next (at t_{n+1}):
/// the scalar form of the step TrackStepper and VehicleStepper take (StepCoefficients).
void step(const TimeIntegrator& integrator, Oscillator& s, double f_n, double f_next) {
  const StepCoefficients c = integrator.coefficients();
  const double effective = s.k + c.mass * s.m + c.damping * s.c;
  const double rhs = f_next + c.previous * (f_n - s.k * s.u - s.c * s.v) +
                     s.m * (c.m_u * s.u + c.m_v * s.v + c.m_a * s.a) +
                     s.c * (c.c_u * s.u + c.c_v * s.v + c.c_a * s.a);
  const double u_new = rhs / effective;
  integrator.relations().update(1, &u_new, &s.u, &s.v, &s.a);
}

/// max_n |u_n - u(t_n)| of the free vibration from u = 1, v = 0 (omega = 2 pi, damping ratio
/// zeta) over 2 s (two periods) in `steps` steps.
double free_vibration_error(double rho, double zeta, int steps) {
  const double omega = 2.0 * std::numbers::pi, duration = 2.0, dt = duration / steps;
  const GeneralizedAlpha integrator(dt, rho);
  Oscillator s;
  s.k = omega * omega;
  s.c = 2.0 * zeta * omega;
  s.u = 1.0;
  s.a = -s.k * s.u;  // consistent: m a0 = f - c v0 - k u0
  const double omega_d = omega * std::sqrt(1.0 - zeta * zeta);
  double error = 0.0;
  for (int n = 1; n <= steps; ++n) {
    step(integrator, s, 0.0, 0.0);
    const double t = n * dt;
    const double exact = std::exp(-zeta * omega * t) *
                         (std::cos(omega_d * t) + zeta * omega / omega_d * std::sin(omega_d * t));
    error = std::max(error, std::abs(s.u - exact));
  }
  return error;
}

TEST(GeneralizedAlpha, ParametersOfChungHulbert) {
  const GeneralizedAlpha integrator(1e-4, 0.9);
  EXPECT_NEAR(integrator.alpha_m(), 0.8 / 1.9, 1e-15);
  EXPECT_NEAR(integrator.alpha_f(), 0.9 / 1.9, 1e-15);
  EXPECT_NEAR(integrator.relations().gamma(), 0.5 - 0.8 / 1.9 + 0.9 / 1.9, 1e-15);
  EXPECT_NEAR(integrator.relations().beta(), 0.25 * std::pow(1.0 - 0.8 / 1.9 + 0.9 / 1.9, 2), 1e-15);
  EXPECT_THROW(GeneralizedAlpha(1e-4, 1.5), std::invalid_argument);
  EXPECT_THROW(GeneralizedAlpha(1e-4, -0.1), std::invalid_argument);
}

// Its beta = (1 - am + af)^2 / 4 and gamma = 1/2 - am + af satisfy the stability bound
// beta >= (1/2 + gamma)^2 / 4 with equality in exact arithmetic; in double the deficit is a few ulp,
// far inside the rule's relative slack of 1e-12: every rho_infinity in [0, 1] constructs.
TEST(GeneralizedAlpha, RoundingStaysInsideTheStabilitySlack) {
  double worst = 0.0;  // the largest relative deficit 1 - beta / beta_min
  for (int i = 0; i <= 10000; ++i) {
    const double rho = i / 10000.0;
    const GeneralizedAlpha integrator(1e-4, rho);
    const double beta = integrator.relations().beta(), gamma = integrator.relations().gamma();
    const double beta_min = 0.25 * (0.5 + gamma) * (0.5 + gamma);
    worst = std::max(worst, 1.0 - beta / beta_min);
  }
  EXPECT_LT(worst, 1e-14);
  std::printf("largest relative deficit of beta below (1/2 + gamma)^2 / 4: %.3g\n", worst);
}

// The constructor refuses what model::check_rho_infinity refuses, with its key.
TEST(GeneralizedAlpha, RefusesRhoOutsideTheUnitInterval) {
  for (const double rho : {std::nextafter(0.0, -1.0), std::nextafter(1.0, 2.0), -0.1, 1.5}) {
    EXPECT_THROW(model::check_rho_infinity(rho), model::InputError) << rho;
    try {
      GeneralizedAlpha(1e-4, rho);
      ADD_FAILURE() << "rho_infinity = " << rho << " accepted";
    } catch (const model::InputError& e) {
      EXPECT_EQ(e.key(), "time.rho_infinity");
    }
  }
  EXPECT_NO_THROW(GeneralizedAlpha(1e-4, 0.0));
  EXPECT_NO_THROW(GeneralizedAlpha(1e-4, 1.0));
}

// Halving the step divides the error (largest over two periods) by 4 (second order): the ratio
// from 800 to 1600 steps within 5 % of 4, undamped and damped, for rho_infinity 0.9, 0.5 and 0.
TEST(GeneralizedAlpha, SecondOrderOnSingleOscillators) {
  for (double rho : {0.9, 0.5, 0.0}) {
    for (double zeta : {0.0, 0.05}) {
      const double e1 = free_vibration_error(rho, zeta, 800), e2 = free_vibration_error(rho, zeta, 1600);
      EXPECT_NEAR(e1 / e2, 4.0, 0.2) << "rho " << rho << " zeta " << zeta << ": " << e1 << ", " << e2;
    }
  }
}

// rho_infinity = 1 is the average-acceleration rule: the same history to round-off (1e-12 of the
// amplitude over 1000 steps), also under a load.
TEST(GeneralizedAlpha, RhoOneIsAverageAcceleration) {
  const double dt = 1e-3;
  const GeneralizedAlpha alpha(dt, 1.0);
  const NewmarkIntegrator newmark(Newmark::average_acceleration(dt));
  Oscillator a, b;
  a.k = b.k = 400.0;
  a.c = b.c = 2.0;
  const auto force = [](int n) { return std::sin(0.01 * n) * 100.0; };
  for (int n = 0; n < 1000; ++n) {
    step(alpha, a, force(n), force(n + 1));
    step(newmark, b, force(n), force(n + 1));
    ASSERT_NEAR(a.u, b.u, 1e-12) << "step " << n;
    ASSERT_NEAR(a.v, b.v, 1e-11) << "step " << n;
  }
}

/// The largest |eigenvalue| of the undamped oscillator's amplification matrix (state u, v, a).
double spectral_radius(const TimeIntegrator& integrator, double omega) {
  Eigen::Matrix3d amplification;
  for (int j = 0; j < 3; ++j) {
    Oscillator s;
    s.k = omega * omega;
    s.u = j == 0 ? 1.0 : 0.0;
    s.v = j == 1 ? 1.0 : 0.0;
    s.a = j == 2 ? 1.0 : 0.0;
    step(integrator, s, 0.0, 0.0);
    amplification.col(j) << s.u, s.v, s.a;
  }
  return Eigen::EigenSolver<Eigen::Matrix3d>(amplification).eigenvalues().cwiseAbs().maxCoeff();
}

// omega dt = 1e6: the spectral radius is rho_infinity (within 1e-3: the triple eigenvalue
// -rho_infinity of the limit splits by about (omega dt)^(-2/3) = 1e-4); omega dt = 1e-3: 1 (no
// damping of the resolved modes).
TEST(GeneralizedAlpha, SpectralRadiusAtInfinityIsRhoInfinity) {
  for (double rho : {0.0, 0.5, 0.9, 1.0}) {
    const GeneralizedAlpha integrator(1.0, rho);
    EXPECT_NEAR(spectral_radius(integrator, 1e6), rho, 1e-3) << "rho " << rho;
    EXPECT_NEAR(spectral_radius(integrator, 1e-3), 1.0, 1e-6) << "rho " << rho;
  }
}

RunSummary run(model::Config config, RecordingSink& sink) {
  const model::Track track(config);
  BandSolver band;
  return run_dynamic_analysis(config, track, band, sink);
}

model::Config with_generalized_alpha(model::Config config, double rho) {
  config.time.integrator = model::TimeIntegratorType::GeneralizedAlpha;
  config.time.rho_infinity = rho;
  return config;
}

// The coupled step (track, half car, Hertz contact, rail kinks) with rho_infinity = 1 follows the
// average-acceleration Newmark run: contact forces to 1e-8 relative, displacements to 1e-12 m.
TEST(GeneralizedAlpha, CoupledRunWithRhoOneIsAverageAcceleration) {
  for (double tolerance : {1e-12, 0.0}) {  // windowed and full step
    model::Config config = testing::compact_config(40);
    config.time.duration = 0.05;
    config.solver.window_tolerance = tolerance;
    RecordingSink newmark, alpha;
    run(config, newmark);
    run(with_generalized_alpha(config, 1.0), alpha);
    ASSERT_EQ(newmark.steps.size(), alpha.steps.size());
    for (std::size_t s = 0; s < newmark.steps.size(); ++s) {
      for (std::size_t j = 0; j < 4; ++j) {
        const double f = newmark.steps[s].contact_force[j];
        ASSERT_NEAR(alpha.steps[s].contact_force[j], f, 1e-8 * std::abs(f)) << "step " << s;
      }
      for (int k = 0; k < kProbeCount; ++k)
        ASSERT_NEAR(alpha.steps[s].probe[k].displacement, newmark.steps[s].probe[k].displacement, 1e-12);
    }
  }
}

/// The compact car (default track, contact and car otherwise) standing on the rail from rest: it
/// settles onto the Hertz contacts, a smooth non-linear transient of the whole coupled step (a
/// running train's load crosses the rail elements, which is not smooth in time, so its errors do
/// not show a clean order). With time step dt, generalized-alpha rho_infinity = 0.9, at t = 0.02 s:
/// the leading wheel's contact force, the rail deflection at the probe, the carbody bounce and the
/// leading wheelset's displacement.
std::array<double, 4> coupled_final_state(double dt) {
  model::Config config = with_generalized_alpha(testing::compact_config(40), 0.9);
  config.time.duration = 0.02;
  config.time.step = dt;
  config.analysis.start = model::StartState::Rest;
  config.vehicle.speed = 0.0;
  RecordingSink sink;
  run(config, sink);
  const testing::RecordedStep& last = sink.steps.back();
  return {last.contact_force[0], last.probe[static_cast<int>(Probe::RailMidspan)].displacement,
          last.vehicle_displacement[0], last.vehicle_displacement[6]};
}

// Observed order >= 2 - 0.2 from dt = 5e-5 to 2.5e-5 against a fine-step reference (dt / 32) on the
// coupled step (measured: 4.2, 3.7, 2.05, 2.6).
TEST(GeneralizedAlpha, SecondOrderOnTheCoupledStep) {
  const double dt = 5e-5;
  const std::array<double, 4> reference = coupled_final_state(dt / 32.0);
  const std::array<double, 4> coarse = coupled_final_state(dt), fine = coupled_final_state(dt / 2.0);
  for (std::size_t q = 0; q < 4; ++q) {
    const double order = std::log2(std::abs(coarse[q] - reference[q]) / std::abs(fine[q] - reference[q]));
    std::printf("quantity %zu: errors %.3e, %.3e, observed order %.2f\n", q,
                std::abs(coarse[q] - reference[q]), std::abs(fine[q] - reference[q]), order);
    EXPECT_GE(order, 1.8) << "quantity " << q;
  }
}

// The paper's case (the default input): the maxima with rho_infinity = 0.9 within 0.5 %
// (displacements) and 1 % (forces) of average-acceleration Newmark's.
TEST(GeneralizedAlpha, PaperMaximaCloseToNewmark) {
  const model::Config config;
  RecordingSink newmark_sink, alpha_sink;
  const Maxima n = run(config, newmark_sink).maxima;
  const Maxima a = run(with_generalized_alpha(config, 0.9), alpha_sink).maxima;
  const auto check = [](const char* what, double newmark, double alpha, double tolerance) {
    std::printf("%-28s newmark %.6e  generalized-alpha %.6e  %+.3f %%\n", what, newmark, alpha,
                100.0 * (alpha - newmark) / newmark);
    EXPECT_NEAR(alpha, newmark, tolerance * std::abs(newmark)) << what;
  };
  for (int k = 0; k < kProbeCount; ++k)
    check(kProbeNames[k], n.probe[k].displacement, a.probe[k].displacement, 0.005);
  check("wheel_rail_force_max", n.wheel_rail_force_max, a.wheel_rail_force_max, 0.01);
  check("wheel_rail_force_min", n.wheel_rail_force_min, a.wheel_rail_force_min, 0.01);
  check("rail_sleeper_force", n.rail_sleeper_force, a.rail_sleeper_force, 0.01);
  check("sleeper_ballast_force", n.sleeper_ballast_force, a.sleeper_ballast_force, 0.01);
}

}  // namespace
}  // namespace dati::solver
