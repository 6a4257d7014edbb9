// The Timoshenko / Euler-Bernoulli rail element (docs/model.md, "Rail element") and the rail's Rayleigh
// damping.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "model/beam_element.hpp"
#include "model/track.hpp"

namespace dati::model {
namespace {

constexpr double kPi = std::numbers::pi;

Eigen::Matrix4d stiffness(const ElementMatrices& e) {
  Eigen::Matrix4d m;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) m(i, j) = e.K(i, j);
  return m;
}
Eigen::Matrix4d mass(const ElementMatrices& e) {
  Eigen::Matrix4d m;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) m(i, j) = e.M(i, j);
  return m;
}

/// UIC60: E 210 GPa, G 81 GPa, kappa 0.40, A 76.9 cm^2, I 3055 cm^4, rho 7850.
RailParams uic60(BeamTheory theory) {
  RailParams rail;
  rail.beam = theory;
  rail.youngs_modulus = 210e9;
  rail.shear_modulus = 81e9;
  rail.shear_coefficient = 0.40;
  rail.area = 76.9e-4;
  rail.second_moment = 3055e-8;
  rail.mass_per_length = 7850.0 * rail.area;
  return rail;
}

// The sections and lengths the element tests run over: Timoshenko from short (Phi = 16) to long
// elements (Phi = 0.03), and Euler-Bernoulli.
struct Case {
  BeamTheory theory;
  double length;
};
const Case kCases[] = {{BeamTheory::Timoshenko, 0.1375},
                       {BeamTheory::Timoshenko, 0.55},
                       {BeamTheory::Timoshenko, 3.0},
                       {BeamTheory::EulerBernoulli, 0.1375},
                       {BeamTheory::EulerBernoulli, 3.0}};

TEST(RailElement, MatricesAreExactlySymmetric) {
  for (const Case& c : kCases) {
    const ElementMatrices e = beam_element(rail_section(uic60(c.theory)), c.length, 3.0, 2e-5);
    // Each mirrored pair is computed by the same expression, so symmetry is exact (tolerance 0).
    for (int i = 0; i < 4; ++i) {
      for (int j = 0; j < 4; ++j) {
        EXPECT_EQ(e.K(i, j), e.K(j, i));
        EXPECT_EQ(e.M(i, j), e.M(j, i));
        EXPECT_EQ(e.C(i, j), e.C(j, i));
      }
    }
  }
}

TEST(RailElement, StiffnessHasExactlyTheTwoRigidModesAndMassIsPositiveDefinite) {
  for (const Case& c : kCases) {
    const ElementMatrices e = beam_element(rail_section(uic60(c.theory)), c.length);
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> k(stiffness(e));
    const double largest = k.eigenvalues().maxCoeff();
    // Rigid modes are zero up to round-off of entries of size `largest` (a few ulp, 1e-13 relative);
    // the smallest elastic eigenvalue is orders of magnitude above that (> 1e-6 relative here).
    EXPECT_LT(std::abs(k.eigenvalues()(0)), 1e-13 * largest) << c.length;
    EXPECT_LT(std::abs(k.eigenvalues()(1)), 1e-13 * largest) << c.length;
    EXPECT_GT(k.eigenvalues()(2), 1e-6 * largest) << c.length;
    // The two rigid modes: translation w = 1, and rotation w = x, theta = 1.
    const Eigen::Vector4d translation(1.0, 0.0, 1.0, 0.0);
    const Eigen::Vector4d rotation(0.0, 1.0, c.length, 1.0);
    EXPECT_LT((stiffness(e) * translation).norm(), 1e-13 * largest);
    EXPECT_LT((stiffness(e) * rotation).norm(), 1e-13 * largest * c.length);

    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> m(mass(e));
    EXPECT_GT(m.eigenvalues()(0), 0.0) << c.length;

    // Held at node 1 (a cantilever), the stiffness is positive definite.
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> held(stiffness(e).bottomRightCorner<2, 2>());
    EXPECT_GT(held.eigenvalues()(0), 0.0) << c.length;
  }
}

TEST(RailElement, OneElementCantileverTipDeflectionIsExact) {
  const RailParams rail = uic60(BeamTheory::Timoshenko);
  const BeamSection section = rail_section(rail);
  const double EI = rail.youngs_modulus * rail.second_moment;
  const double kGA = rail.shear_coefficient * rail.shear_modulus * rail.area;
  const double P = 1e5;
  for (const double L : {0.1, 0.55, 4.0}) {
    const ElementMatrices e = beam_element(section, L);
    const Eigen::Vector2d tip = stiffness(e).bottomRightCorner<2, 2>().ldlt().solve(Eigen::Vector2d(P, 0.0));
    // Bending + shear: P L^3 / 3 EI + P L / kappa G A; the cross-section rotation is P L^2 / 2 EI.
    // The element is exact for statics, so only round-off of a 2x2 solve remains (1e-12 relative).
    EXPECT_NEAR(tip(0), P * L * L * L / (3.0 * EI) + P * L / kGA, 1e-12 * tip(0)) << L;
    EXPECT_NEAR(tip(1), P * L * L / (2.0 * EI), 1e-12 * tip(1)) << L;
  }
}

TEST(RailElement, ClosedFormMatricesEqualQuadratureOfTheShapeFunctions) {
  // K = int EI psi'^2 + kappa G A (w' - psi)^2 dx, M = int rho A w^2 + rho I psi^2 dx with the
  // interdependent shape functions; 4-point Gauss is exact for these degree-6 integrands, so both
  // agree to round-off (1e-12 of the largest entry).
  const double gauss_x[4] = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563,
                             0.8611363115940526};
  const double gauss_w[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461, 0.3478548451374538};
  for (const Case& c : kCases) {
    const BeamSection s = rail_section(uic60(c.theory));
    const double L = c.length;
    Eigen::Matrix4d k = Eigen::Matrix4d::Zero(), m = Eigen::Matrix4d::Zero();
    for (int q = 0; q < 4; ++q) {
      const double xi = 0.5 * (gauss_x[q] + 1.0);
      const double weight = 0.5 * gauss_w[q] * L;
      const double h = 1e-6;  // central differences of cubics in xi: error ~h^2 * 1e-16-scaled terms
      const auto w = beam_deflection_shape(s, L, xi);
      const auto psi = beam_rotation_shape(s, L, xi);
      const auto wp = beam_deflection_shape(s, L, xi + h), wm = beam_deflection_shape(s, L, xi - h);
      const auto pp = beam_rotation_shape(s, L, xi + h), pm = beam_rotation_shape(s, L, xi - h);
      Eigen::Vector4d nw, np, dw, dp;
      for (int i = 0; i < 4; ++i) {
        nw(i) = w[static_cast<std::size_t>(i)];
        np(i) = psi[static_cast<std::size_t>(i)];
        dw(i) = (wp[static_cast<std::size_t>(i)] - wm[static_cast<std::size_t>(i)]) / (2.0 * h * L);
        dp(i) = (pp[static_cast<std::size_t>(i)] - pm[static_cast<std::size_t>(i)]) / (2.0 * h * L);
      }
      const Eigen::Vector4d shear = dw - np;
      k += weight * s.bending_stiffness * dp * dp.transpose();
      if (s.shear_flexibility > 0.0)
        k += weight * (s.bending_stiffness / s.shear_flexibility) * shear * shear.transpose();
      m += weight * (s.mass_per_length * nw * nw.transpose() + s.rotary_inertia * np * np.transpose());
    }
    const ElementMatrices e = beam_element(s, L);
    // Central differences of cubic polynomials are exact up to round-off amplified by 1/h:
    // ~1e-16 / 1e-6 = 1e-10 relative, hence the stiffness tolerance 1e-8; the mass has no derivative.
    EXPECT_LT((k - stiffness(e)).norm(), 1e-8 * stiffness(e).norm()) << L;
    EXPECT_LT((m - mass(e)).norm(), 1e-12 * mass(e).norm()) << L;
    if (c.theory == BeamTheory::EulerBernoulli) {
      // For EB the shape functions must give w' = psi exactly (no shear strain).
      EXPECT_EQ(s.shear_flexibility, 0.0);
    }
  }
}

TEST(RailElement, ShapeFunctionsInterpolateTheNodalValues) {
  for (const Case& c : kCases) {
    const BeamSection s = rail_section(uic60(c.theory));
    const auto w0 = beam_deflection_shape(s, c.length, 0.0), w1 = beam_deflection_shape(s, c.length, 1.0);
    const auto p0 = beam_rotation_shape(s, c.length, 0.0), p1 = beam_rotation_shape(s, c.length, 1.0);
    const std::array<double, 4> e0{1, 0, 0, 0}, e1{0, 1, 0, 0}, e2{0, 0, 1, 0}, e3{0, 0, 0, 1};
    for (std::size_t i = 0; i < 4; ++i) {
      // Polynomial evaluation at 0 and 1: exact up to a few ulp (1e-14; the L factor is O(1) here).
      EXPECT_NEAR(w0[i], e0[i], 1e-14);
      EXPECT_NEAR(w1[i], e2[i], 1e-14);
      EXPECT_NEAR(p0[i], e1[i], 1e-14);
      EXPECT_NEAR(p1[i], e3[i], 1e-14);
    }
  }
}

TEST(RailElement, InteriorComplianceEqualsTheCondensationOfTheSplitElement) {
  for (const Case& c : kCases) {
    const BeamSection s = rail_section(uic60(c.theory));
    const double L = c.length;
    for (const double xi : {0.1, 0.25, 0.5, 0.8, 0.97}) {
      // Split at xi into two elements (exact for statics), hold the outer nodes, condense onto the
      // middle node: the (w, w) entry of the inverse of its 2x2 stiffness is the compliance.
      const double a = xi * L, b = L - a;
      const Eigen::Matrix4d ka = stiffness(beam_element(s, a)), kb = stiffness(beam_element(s, b));
      const Eigen::Matrix2d middle = ka.bottomRightCorner<2, 2>() + kb.topLeftCorner<2, 2>();
      const double condensed = middle.inverse()(0, 0);
      // Both are exact; they differ by the round-off of a 2x2 inverse of a matrix whose condition
      // number is below 1e6 here: 1e-10 relative.
      EXPECT_NEAR(beam_interior_compliance(s, L, xi), condensed, 1e-10 * condensed) << L << " " << xi;
      if (c.theory == BeamTheory::EulerBernoulli) {
        const double green = a * a * a * b * b * b / (3.0 * s.bending_stiffness * L * L * L);
        EXPECT_NEAR(beam_interior_compliance(s, L, xi), green, 1e-13 * green);
      }
    }
    EXPECT_EQ(beam_interior_compliance(s, L, 0.0), 0.0);
    EXPECT_EQ(beam_interior_compliance(s, L, 1.0), 0.0);
  }
}

/// Lower root omega (rad/s) of the Timoshenko dispersion quartic (Timoshenko beam theory) at wavenumber q
/// (rad/m): (rho^2 I / kappa G) w^4 - [rho A + (rho I + E I rho / kappa G) q^2] w^2 + E I q^4 = 0.
double timoshenko_frequency(const RailParams& r, double q) {
  const double rho = r.mass_per_length / r.area;
  const double a4 = rho * rho * r.second_moment / (r.shear_coefficient * r.shear_modulus);
  const double a2 = rho * r.area + (rho * r.second_moment + r.youngs_modulus * r.second_moment * rho /
                                                                (r.shear_coefficient * r.shear_modulus)) *
                                       q * q;
  const double a0 = r.youngs_modulus * r.second_moment * q * q * q * q;
  // Lower root of a4 x^2 - a2 x + a0 = 0 in x = w^2, in the cancellation-free form 2 a0 / (a2 + sqrt).
  const double x = 2.0 * a0 / (a2 + std::sqrt(a2 * a2 - 4.0 * a4 * a0));
  return std::sqrt(x);
}

double euler_bernoulli_frequency(const RailParams& r, double q) {
  return q * q * std::sqrt(r.youngs_modulus * r.second_moment / r.mass_per_length);
}

/// Lowest natural frequencies (Hz) of a rail over `bays` spans of length a on rigid point supports
/// (w = 0 at every support, theta free), `per_bay` elements per span, consistent mass.
std::vector<double> rail_on_rigid_supports(const RailParams& rail, double a, int bays, int per_bay,
                                           int modes) {
  const BeamSection s = rail_section(rail);
  const int nodes = bays * per_bay + 1;
  const int n = 2 * nodes;
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n, n), M = Eigen::MatrixXd::Zero(n, n);
  const ElementMatrices e = beam_element(s, a / per_bay);
  for (int el = 0; el < nodes - 1; ++el) {
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) {
        K(2 * el + i, 2 * el + j) += e.K(i, j);
        M(2 * el + i, 2 * el + j) += e.M(i, j);
      }
  }
  std::vector<int> free;
  for (int node = 0; node < nodes; ++node) {
    if (node % per_bay != 0) free.push_back(2 * node);  // w held at the supports
    free.push_back(2 * node + 1);
  }
  const auto m = static_cast<Eigen::Index>(free.size());
  Eigen::MatrixXd Kf(m, m), Mf(m, m);
  for (Eigen::Index i = 0; i < m; ++i)
    for (Eigen::Index j = 0; j < m; ++j) {
      Kf(i, j) = K(free[static_cast<std::size_t>(i)], free[static_cast<std::size_t>(j)]);
      Mf(i, j) = M(free[static_cast<std::size_t>(i)], free[static_cast<std::size_t>(j)]);
    }
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> solver(Kf, Mf);
  std::vector<double> f;
  for (int k = 0; k < modes; ++k) f.push_back(std::sqrt(solver.eigenvalues()(k)) / (2.0 * kPi));
  return f;
}

TEST(RailElement, PinnedPinnedFrequencyOfUic60) {
  const RailParams timoshenko = uic60(BeamTheory::Timoshenko);
  const RailParams bernoulli = uic60(BeamTheory::EulerBernoulli);
  // The analytic roots against the reference frequencies, quoted rounded to 1 Hz (tolerance 0.5 Hz).
  EXPECT_NEAR(timoshenko_frequency(timoshenko, kPi / 0.6) / (2 * kPi), 1069.0, 0.5);
  EXPECT_NEAR(timoshenko_frequency(timoshenko, kPi / 0.65) / (2 * kPi), 941.0, 0.5);
  EXPECT_NEAR(euler_bernoulli_frequency(bernoulli, kPi / 0.6) / (2 * kPi), 1422.0, 0.5);

  // A multi-bay rail on rigid supports: its lowest mode is the pinned-pinned mode (wavelength 2a).
  // The requirement: 1 % with >= 4 elements per bay. Measured: +0.998 % (a = 0.6 m) and
  // +0.91 % (0.65 m) at 4 elements per bay, falling as h^2 (see the convergence test below) to
  // 0.25 % at 8 and 0.063 % at 16 elements per bay; we assert 1 % at 4 and 8 / 4^k % beyond.
  for (const double a : {0.6, 0.65}) {
    const double analytic = timoshenko_frequency(timoshenko, kPi / a) / (2 * kPi);
    for (const int per_bay : {4, 8, 16}) {
      const double fe = rail_on_rigid_supports(timoshenko, a, 8, per_bay, 1)[0];
      std::printf("pinned-pinned a = %.2f m, %d elements per bay: %.2f Hz, analytic %.2f Hz, %+.3f %%\n", a,
                  per_bay, fe, analytic, 100.0 * (fe / analytic - 1.0));
      const double bound = 0.01 * (per_bay == 4 ? 1.0 : 16.0 / (per_bay * per_bay) * 1.1);
      EXPECT_NEAR(fe, analytic, bound * analytic) << "a = " << a << ", " << per_bay << " elements per bay";
    }
  }
  const double eb_analytic = euler_bernoulli_frequency(bernoulli, kPi / 0.6) / (2 * kPi);
  const double eb_fe = rail_on_rigid_supports(bernoulli, 0.6, 8, 4, 1)[0];
  EXPECT_NEAR(eb_fe, eb_analytic, 0.01 * eb_analytic);
}

TEST(RailElement, SimplySupportedFrequenciesConvergeToTheAnalyticValues) {
  // One simply supported span of 1.2 m, modes n = 1..3 (q = n pi / 1.2), analytic from the quartic
  // (Timoshenko) or q^2 sqrt(EI/m) (Euler-Bernoulli). Rayleigh-Ritz: the FE frequencies bound the
  // analytic ones from above and decrease monotonically with refinement.
  // Rates: Euler-Bernoulli (cubic Hermite, consistent mass) converges as h^4. The interdependent
  // Timoshenko element is exact for statics, but once the element is short against the shear length
  // sqrt(EI / kappa G A) = 0.16 m (Phi = 12 EI / (kappa G A L^2) >> 1) its rotation field is in effect
  // linear and the frequency error falls as h^2 (measured ratio 4.0-4.1 per halving; 0.998 % for the
  // pinned-pinned mode at 4 elements per 0.6 m bay, within the required 1 %).
  // We require observed orders >= 1.9 (Timoshenko) and >= 3.9 (EB) per halving, once the mesh has
  // >= 4 elements per half wave of the mode, while the error is above 1e-7 (the dense generalized
  // eigensolver's round-off floor grows as h^-4 with the conditioning and reaches ~1e-8 at 64 EB
  // elements).
  const double span = 1.2;
  for (const BeamTheory theory : {BeamTheory::Timoshenko, BeamTheory::EulerBernoulli}) {
    const RailParams rail = uic60(theory);
    const double order = theory == BeamTheory::Timoshenko ? 1.9 : 3.9;
    std::vector<double> previous_f, previous_error;
    for (const int elements : {4, 8, 16, 32, 64}) {
      const std::vector<double> f = rail_on_rigid_supports(rail, span, 1, elements, 3);
      std::vector<double> error;
      for (int n = 1; n <= 3; ++n) {
        const double q = n * kPi / span;
        const double analytic = (theory == BeamTheory::Timoshenko ? timoshenko_frequency(rail, q)
                                                                  : euler_bernoulli_frequency(rail, q)) /
                                (2 * kPi);
        const double fe = f[static_cast<std::size_t>(n - 1)];
        error.push_back((fe - analytic) / analytic);
        // Upper bound up to the round-off of the eigensolver (1e-12 relative).
        EXPECT_GT(fe, analytic * (1.0 - 1e-12)) << "mode " << n << ", " << elements << " elements";
      }
      if (!previous_error.empty()) {
        for (std::size_t n = 0; n < 3; ++n) {
          EXPECT_LE(f[n], previous_f[n] * (1.0 + 1e-12)) << "monotone, mode " << n + 1;
          if (elements >= 8 * static_cast<int>(n + 1) && previous_error[n] > 1e-7) {
            EXPECT_GT(previous_error[n] / error[n], std::pow(2.0, order))
                << "mode " << n + 1 << " at " << elements << " elements";
          }
        }
      }
      previous_f = f;
      previous_error = error;
    }
    // At 64 elements (L = 1.9 cm), measured errors of modes 1-3: Timoshenko 1.5e-5, 1.5e-4, 5.2e-4;
    // EB 8e-9 (round-off floor), 6.5e-8, 3.3e-7. Bounds: 2x the largest.
    for (std::size_t n = 0; n < 3; ++n) {
      EXPECT_LT(previous_error[n], theory == BeamTheory::Timoshenko ? 1e-3 : 1e-6) << "mode " << n + 1;
    }
  }
}

TEST(RayleighDamping, ReproducesTheTwoModalRatios) {
  for (const auto& [z1, f1, z2, f2] :
       {std::array<double, 4>{0.02, 100.0, 0.05, 2000.0}, std::array<double, 4>{0.01, 50.0, 0.01, 500.0},
        std::array<double, 4>{0.03, 300.0, 0.02, 900.0}}) {
    const RayleighCoefficients r = rayleigh_from_ratios(z1, f1, z2, f2);
    auto ratio = [&](double f) {
      const double w = 2 * kPi * f;
      return r.alpha / (2 * w) + r.beta * w / 2;  // paper eq. (3)
    };
    // A 2x2 solve and its back substitution: round-off only (1e-13 relative).
    EXPECT_NEAR(ratio(f1), z1, 1e-13 * z1);
    EXPECT_NEAR(ratio(f2), z2, 1e-13 * z2);
  }
  const RayleighCoefficients none = rayleigh_from_ratios(0.0, 100.0, 0.0, 100.0);
  EXPECT_EQ(none.alpha, 0.0);
  EXPECT_EQ(none.beta, 0.0);
}

TEST(RayleighDamping, RejectsInputsWithoutAPhysicalSolution) {
  EXPECT_THROW(rayleigh_from_ratios(0.02, 100.0, 0.05, 100.0), std::invalid_argument);  // equal frequencies
  EXPECT_THROW(rayleigh_from_ratios(-0.01, 100.0, 0.05, 2000.0), std::invalid_argument);
  EXPECT_THROW(rayleigh_from_ratios(0.02, 0.0, 0.05, 2000.0), std::invalid_argument);
  EXPECT_THROW(rayleigh_from_ratios(0.0, 100.0, 0.05, 2000.0), std::invalid_argument);  // alpha < 0
  try {
    rayleigh_from_ratios(0.02, 100.0, 0.05, 100.0);
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("rail.damping_frequency_2 = 100"), std::string::npos) << e.what();
  }
}

TEST(RayleighDamping, TheTrackRailElementsCarryAlphaMPlusBetaK) {
  Config config;
  config.rail.damping_ratio_1 = 0.02;
  config.rail.damping_ratio_2 = 0.05;
  const Track track(config);
  const RayleighCoefficients r = track.rail_damping();
  EXPECT_GT(r.alpha, 0.0);
  EXPECT_GT(r.beta, 0.0);
  bool seen = false;
  track.for_each_element([&](const ElementView& view) {
    if (view.kind != ElementKind::RailBeam || seen) return;
    seen = true;
    const ElementMatrices& e = track.prototype(view.prototype);
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) {
        // alpha M + beta K evaluated in the same order: equal to the last ulp (1e-15 relative).
        const double expected = r.alpha * e.M(i, j) + r.beta * e.K(i, j);
        EXPECT_NEAR(e.C(i, j), expected,
                    1e-15 * (std::abs(r.alpha * e.M(i, j)) + std::abs(r.beta * e.K(i, j))));
      }
  });
  EXPECT_TRUE(seen);
}

}  // namespace
}  // namespace dati::model
