// The track's statics against beam-on-elastic-foundation theory (Hetényi; docs/validation.md), the rail
// interpolation at any x, the support elements and the forces in them, and input checks.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "model/track.hpp"
#include "tests/model_testing.hpp"

namespace dati::model {
namespace {

using testing::solve_static;
using testing::winkler_config;

constexpr double kPi = std::numbers::pi;
constexpr double kLoad = 100e3;  // N, the reference load

/// Static deflection of the track under kLoad at rail node `node`.
Eigen::VectorXd deflection_under_node_load(const Track& track, std::int64_t node) {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(track.dofs().size()));
  f(track.dofs().rail_deflection(node)) = kLoad;
  return solve_static(track, f);
}

/// Static deflection under kLoad at x through the consistent nodal loads of rail_point, and the rail
/// deflection under the load (nodal interpolation plus the interior compliance).
double deflection_under_load_at(const Track& track, double x, Eigen::VectorXd* u_out = nullptr) {
  const RailPoint point = track.rail_point(x);
  Eigen::VectorXd f = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(track.dofs().size()));
  for (std::size_t k = 0; k < 4; ++k) f(point.dofs[k]) += point.weights[k] * kLoad;
  const Eigen::VectorXd u = solve_static(track, f);
  double w = point.interior_compliance * kLoad;
  for (std::size_t k = 0; k < 4; ++k) w += point.weights[k] * u(point.dofs[k]);
  if (u_out != nullptr) *u_out = u;
  return w;
}

double rail_at(const Track& track, const Eigen::VectorXd& u, double x) {
  const RailPoint point = track.rail_point(x);
  double w = 0.0;
  for (std::size_t k = 0; k < 4; ++k) w += point.weights[k] * u(point.dofs[k]);
  return w;
}

/// Sagging bending moment (N m) at the left node of the rail element that starts at `node`: the
/// element's end moment (K_e u_e)[1], exact for an element without load between its nodes. With w
/// down and theta = dw/dx the end moment on the element's left end is -EI w'' = the sagging moment.
double moment_at_node(const Track& track, const Eigen::VectorXd& u, std::int64_t node) {
  const ElementMatrices rail = beam_element(track.rail_section(), track.element_length(0));
  const DofIndex d[4] = {track.dofs().rail_deflection(node), track.dofs().rail_rotation(node),
                         track.dofs().rail_deflection(node + 1), track.dofs().rail_rotation(node + 1)};
  double m = 0.0;
  for (int j = 0; j < 4; ++j) m += rail.K(1, j) * u(d[j]);
  return m;
}

/// Hetényi's infinite EB beam on a Winkler foundation, point load P at x = 0.
struct Hetenyi {
  double EI, k;
  double beta() const { return std::pow(k / (4.0 * EI), 0.25); }
  double w(double x) const {
    const double b = beta() * std::abs(x);
    return kLoad * beta() / (2.0 * k) * std::exp(-b) * (std::cos(b) + std::sin(b));
  }
  double moment(double x) const {
    const double b = beta() * std::abs(x);
    return kLoad / (4.0 * beta()) * std::exp(-b) * (std::cos(b) - std::sin(b));
  }
};

// The continuous foundation approximated by dense discrete supports (a lumped spring k a every a
// replaces the distributed one; the elements themselves are exact for statics). Measured relative
// errors at a = 0.05 m (beta a = 0.056) and, in brackets, at a = 0.025 m:
//   w(0)  -6.8e-8 [-4.2e-9]: O((beta a)^4), the leading lumping error cancels for a load over a support;
//   M(0)  -5.2e-4 [-1.3e-4]: -(beta a)^2 / 6, O((beta a)^2) (the support under the load takes its
//         reaction at a point);
//   zero crossing +4.1e-4 m [+1.6e-4 m] (mostly the linear interpolation between nodes);
//   uplift at pi / beta: 7e-10 w(0).
// Bounds: about 3x the measured error at a = 0.05 m, so that a change in the element shows.
TEST(Hetenyi, ContinuousFoundationDeflectionMomentZeroCrossingAndUplift) {
  const double k = 40e6;
  const double a = 0.05;
  const std::int64_t sleepers = 401;  // 20 m: the ends are 10 m = 11 / beta from the load
  const Track track(winkler_config(k, a, sleepers, BeamTheory::EulerBernoulli));
  const Hetenyi exact{track.rail_section().bending_stiffness, k};
  const double beta = exact.beta();
  const double ba2 = beta * a * beta * a;

  // The reference figures themselves (5 significant digits: half a unit of the last).
  EXPECT_NEAR(beta, 1.11736, 0.000005);
  EXPECT_NEAR(exact.w(0.0), 1.3967e-3, 0.00005e-3);
  EXPECT_NEAR(exact.moment(0.0), 22.374e3, 0.0005e3);

  const std::int64_t load_node = track.dofs().rail_node_of_sleeper(track.middle_sleeper());
  const double x0 = track.rail_node_x(load_node);
  const Eigen::VectorXd u = deflection_under_node_load(track, load_node);
  const double w0 = u(track.dofs().rail_deflection(load_node));
  EXPECT_NEAR(w0, exact.w(0.0), 2e-7 * exact.w(0.0));
  const double m0 = moment_at_node(track, u, load_node);
  EXPECT_NEAR(m0, exact.moment(0.0), 0.5 * ba2 * exact.moment(0.0));  // 0.5 (beta a)^2 = 3x (beta a)^2 / 6

  // First zero crossing to the right of the load: 3 pi / 4 beta = 2.109 m, by linear interpolation
  // between the nodes (error <= a^2/8 |w''/w'|, a few 1e-4 m here).
  double crossing = -1.0;
  for (std::int64_t n = load_node; n + 1 < track.dofs().rail_nodes(); ++n) {
    const double wa = u(track.dofs().rail_deflection(n)), wb = u(track.dofs().rail_deflection(n + 1));
    if (wa > 0.0 && wb <= 0.0) {
      crossing = track.rail_node_x(n) + track.element_length(0) * wa / (wa - wb) - x0;
      break;
    }
  }
  EXPECT_NEAR(crossing, 3.0 * kPi / (4.0 * beta), 1.2e-3);
  EXPECT_NEAR(3.0 * kPi / (4.0 * beta), 2.109, 0.0005);

  // Uplift at pi / beta: w = -e^(-pi) w(0) = -0.0432 w(0); bound on the scale of w(0).
  const double uplift = rail_at(track, u, x0 + kPi / beta);
  EXPECT_NEAR(uplift, -std::exp(-kPi) * exact.w(0.0), 3e-9 * exact.w(0.0));
  EXPECT_NEAR(-std::exp(-kPi), -0.0432, 0.00005);
}

// Discrete supports: the reference gives, for the EB rail on supports K = 60 MN/m every 0.6 m,
// 0.6991 mm over a support and 0.7087 mm at mid-span (Winkler: 0.7025 mm). The elements are exact for
// statics, so the only model error is the ends (semi-infinite, 12 m = 17 / beta from the load):
// negligible. Measured 0.699087 and 0.708737 mm. Tolerance: half a unit of the quoted 4th digit,
// 0.00005 mm.
TEST(Hetenyi, DiscreteSupportsOverASupportAndAtMidSpan) {
  const double a = 0.6;
  const double K = 60e6;
  Config config = winkler_config(K / a, a, 41, BeamTheory::EulerBernoulli);
  const Track track(config);
  const std::int64_t middle = track.middle_sleeper();
  const Eigen::VectorXd u = deflection_under_node_load(track, track.dofs().rail_node_of_sleeper(middle));
  EXPECT_NEAR(u(track.dofs().rail_deflection(track.dofs().rail_node_of_sleeper(middle))), 0.6991e-3,
              0.00005e-3);

  // Mid-span with one element per bay: the load lies inside an element; rail_point's consistent loads
  // and interior compliance must give the same as a model with a node there (2 elements per bay).
  const double midspan = track.sleeper_x(middle) + 0.5 * a;
  const double w_mid = deflection_under_load_at(track, midspan);
  EXPECT_NEAR(w_mid, 0.7087e-3, 0.00005e-3);
  config.track.elements_per_bay = 2;
  const Track refined(config);
  const Eigen::VectorXd u2 =
      deflection_under_node_load(refined, refined.dofs().rail_node_of_sleeper(middle) + 1);
  // Both models are exact for this load: agreement to the sparse solve's round-off (1e-10).
  EXPECT_NEAR(w_mid, u2(refined.dofs().rail_deflection(refined.dofs().rail_node_of_sleeper(middle) + 1)),
              1e-10 * w_mid);

  const Hetenyi winkler{track.rail_section().bending_stiffness, K / a};
  EXPECT_NEAR(winkler.w(0.0), 0.7025e-3, 0.00005e-3);
}

TEST(RailPoint, InteriorLoadEqualsANodeThereForTimoshenkoToo) {
  // The paper's track (Timoshenko, 2 elements per bay): a load at a third of an element, through
  // rail_point, against a model with 3x the elements (a node at that point). Both are exact for
  // statics (the elements are), so they agree to the solves' round-off: 1e-9 relative.
  Config config;
  config.track.sleepers = 21;
  config.track.ends = TrackEnds::Free;
  const Track coarse(config);
  config.track.elements_per_bay = 6;
  const Track fine(config);
  const std::int64_t node_fine = fine.dofs().rail_node_of_sleeper(10) + 1;  // 1/3 into bay 10's first element
  const double x = fine.rail_node_x(node_fine);
  Eigen::VectorXd u_coarse;
  const double w_coarse = deflection_under_load_at(coarse, x, &u_coarse);
  const Eigen::VectorXd u_fine = deflection_under_node_load(fine, node_fine);
  EXPECT_NEAR(w_coarse, u_fine(fine.dofs().rail_deflection(node_fine)), 1e-9 * w_coarse);
  // And the sleepers below carry the same forces in both models.
  for (std::int64_t i = 8; i <= 12; ++i) {
    EXPECT_NEAR(coarse.pad_force(i, u_coarse.data(), nullptr), fine.pad_force(i, u_fine.data(), nullptr),
                1e-9 * kLoad);
  }
}

TEST(RailPoint, NodesElementsAndRange) {
  Config config;
  config.track.sleepers = 5;
  config.track.elements_per_bay = 2;
  const Track track(config);
  const double le = track.element_length(0);
  const RailPoint start = track.rail_point(0.0);
  EXPECT_EQ(start.element, 0);
  EXPECT_EQ(start.xi, 0.0);
  EXPECT_EQ(start.weights[0], 1.0);
  EXPECT_EQ(start.interior_compliance, 0.0);
  const RailPoint end = track.rail_point(track.length());
  EXPECT_EQ(end.element, track.dofs().rail_nodes() - 2);
  EXPECT_EQ(end.xi, 1.0);
  EXPECT_EQ(end.dofs[2], track.dofs().rail_deflection(track.dofs().rail_nodes() - 1));
  const RailPoint inside = track.rail_point(2.5 * le);
  EXPECT_EQ(inside.element, 2);
  EXPECT_NEAR(inside.xi, 0.5, 1e-12);
  EXPECT_EQ(inside.dofs[0], track.dofs().rail_deflection(2));
  EXPECT_EQ(inside.dofs[1], track.dofs().rail_rotation(2));
  EXPECT_EQ(inside.dofs[3], track.dofs().rail_rotation(3));
  EXPECT_GT(inside.interior_compliance, 0.0);
  EXPECT_THROW(track.rail_point(-1e-9), std::out_of_range);
  EXPECT_THROW(track.rail_point(track.length() + 1e-9), std::out_of_range);
}

// Timoshenko shear raises the deflection under the load: ratio to EB 1.048 / 1.075 / 1.105 at
// k = 40 / 100 / 200 MN/m^2 (the Hetényi reference). The continuous Timoshenko beam on a Winkler foundation
// (EI w'''' - (EI k / kappa G A) w'' + k w = P delta - (EI / kappa G A) P delta'') gives, with
// g = EI / kappa G A and by Fourier transform,
//   w(0) = (P / 2) (1 / sqrt(k) + g / sqrt(EI)) / sqrt(2 sqrt(EI k) + g k),
// so the ratio is (1 + g s) / sqrt(1 + g s / 2), s = sqrt(k / EI).
double timoshenko_ratio(double EI, double g, double k) {
  const double s = std::sqrt(k / EI);
  return (1.0 + g * s) / std::sqrt(1.0 + 0.5 * g * s);
}

TEST(Hetenyi, TimoshenkoToEulerBernoulliDeflectionRatio) {
  // Dense supports at a = 0.02 m (beta a <= 0.033). The FE ratio approaches the analytic one as a^2
  // (each support reaction puts a shear kink into the Timoshenko rail): measured differences
  // -7e-6 / -1.9e-5 / -3.8e-5 at a = 0.02 m (-2.9e-5 / -7.4e-5 / -1.5e-4 at 0.04 m). Bound 1e-4.
  // The analytic ratios (1.04759 / 1.07468 / 1.10475) against the quoted 3 digits: 0.0005.
  const double a = 0.02;
  const double quoted[3] = {1.048, 1.075, 1.105};
  const double ks[3] = {40e6, 100e6, 200e6};
  for (int c = 0; c < 3; ++c) {
    const Track eb(winkler_config(ks[c], a, 801, BeamTheory::EulerBernoulli));
    const Track timoshenko(winkler_config(ks[c], a, 801, BeamTheory::Timoshenko));
    const std::int64_t node = eb.dofs().rail_node_of_sleeper(eb.middle_sleeper());
    const double w_eb = deflection_under_node_load(eb, node)(eb.dofs().rail_deflection(node));
    const double w_t = deflection_under_node_load(timoshenko, node)(timoshenko.dofs().rail_deflection(node));
    const double analytic = timoshenko_ratio(eb.rail_section().bending_stiffness,
                                             timoshenko.rail_section().shear_flexibility, ks[c]);
    EXPECT_NEAR(analytic, quoted[c], 0.0005) << "k = " << ks[c];
    EXPECT_NEAR(w_t / w_eb, analytic, 1e-4) << "k = " << ks[c];
  }
}

TEST(Supports, ElementMatricesSeriesStiffnessAndForces) {
  const Config config;  // the paper's track
  const ElementMatrices s = support_element(config.pad, config.sleeper, config.ballast, config.formation);
  EXPECT_EQ(s.kind, ElementKind::Support);
  EXPECT_EQ(s.size, 3);
  EXPECT_EQ(s.K(0, 0), 240e6);
  EXPECT_EQ(s.K(0, 1), -240e6);
  EXPECT_EQ(s.K(1, 1), 240e6 + 70e6);
  EXPECT_EQ(s.K(1, 2), -70e6);
  EXPECT_EQ(s.K(2, 2), 70e6 + 130e6);
  EXPECT_EQ(s.K(0, 2), 0.0);
  EXPECT_EQ(s.C(0, 0), 248e3);
  EXPECT_EQ(s.C(1, 1), 248e3 + 180e3);
  EXPECT_EQ(s.C(2, 2), 180e3 + 62.3e3);
  EXPECT_EQ(s.M(0, 0), 0.0);
  EXPECT_EQ(s.M(1, 1), 320.0);
  EXPECT_EQ(s.M(2, 2), 1400.0);

  const Track track(config);
  const double series = 1.0 / (1.0 / 240e6 + 1.0 / 70e6 + 1.0 / 130e6);
  EXPECT_NEAR(track.support_series_stiffness(0), series, 1e-15 * series);
  EXPECT_NEAR(track.foundation_modulus(0), series / 0.55, 1e-15 * series);

  // Free ends: every newton of the load goes through the pads and the ballast (equilibrium, to the
  // solve's round-off: 1e-9 of the load).
  Config free = config;
  free.track.sleepers = 31;
  free.track.ends = TrackEnds::Free;
  const Track free_track(free);
  const Eigen::VectorXd u =
      deflection_under_node_load(free_track, free_track.dofs().rail_node_of_sleeper(15));
  double pads = 0.0, ballast = 0.0;
  for (std::int64_t i = 0; i < 31; ++i) {
    pads += free_track.pad_force(i, u.data(), nullptr);
    ballast += free_track.ballast_force(i, u.data(), nullptr);
  }
  EXPECT_NEAR(pads, kLoad, 1e-9 * kLoad);
  EXPECT_NEAR(ballast, kLoad, 1e-9 * kLoad);
  EXPECT_GT(free_track.pad_force(15, u.data(), nullptr), 0.0) << "compression is positive";

  // The dashpot terms: a unit relative velocity gives the damping coefficient.
  Eigen::VectorXd zero = Eigen::VectorXd::Zero(u.size()), v = zero;
  v(free_track.dofs().rail_deflection(free_track.dofs().rail_node_of_sleeper(3))) = 1.0;
  EXPECT_EQ(free_track.pad_force(3, zero.data(), v.data()), 248e3);
  v.setZero();
  v(free_track.dofs().sleeper(3)) = 1.0;
  EXPECT_EQ(free_track.pad_force(3, zero.data(), v.data()), -248e3);
  EXPECT_EQ(free_track.ballast_force(3, zero.data(), v.data()), 180e3);
}

TEST(Supports, BallastShearLinksNeighboursOnlyWhenGiven) {
  Config config;
  config.track.sleepers = 10;
  const Track without(config);
  std::int64_t links = 0;
  without.for_each_element([&](const ElementView& view) { links += view.kind == ElementKind::BallastShear; });
  EXPECT_EQ(links, 0);

  config.ballast.shear_stiffness = 78.4e6;
  config.ballast.shear_damping = 80e3;
  const Track with(config);
  links = 0;
  with.for_each_element([&](const ElementView& view) {
    if (view.kind != ElementKind::BallastShear) return;
    EXPECT_EQ(view.dofs[0], with.dofs().ballast(view.index));
    EXPECT_EQ(view.dofs[1], with.dofs().ballast(view.index + 1));
    const ElementMatrices& e = with.prototype(view.prototype);
    EXPECT_EQ(e.K(0, 0), 78.4e6);
    EXPECT_EQ(e.K(0, 1), -78.4e6);
    EXPECT_EQ(e.C(1, 1), 80e3);
    EXPECT_EQ(e.C(1, 0), -80e3);
    ++links;
  });
  EXPECT_EQ(links, 9);

  // Uniform settlement of the ballast stretches no shear link: K u = 0 on the links for equal z_b;
  // a single ballast mass pushed down is held by its own chain and both neighbours (paper eq. 7).
  const auto system = testing::assemble(with);
  const DofIndex b = with.dofs().ballast(5);
  EXPECT_EQ(system.K.coeff(b, b), 70e6 + 130e6 + 2 * 78.4e6);
  EXPECT_EQ(system.K.coeff(b, with.dofs().ballast(4)), -78.4e6);
  EXPECT_EQ(system.K.coeff(b, with.dofs().ballast(6)), -78.4e6);
  EXPECT_EQ(system.C.coeff(b, b), 180e3 + 62.3e3 + 2 * 80e3);
}

TEST(Supports, AssembledTrackMatricesArePositiveDefinite) {
  // The supports hold every DOF, so K is positive definite with any ends; M is positive definite
  // (rail elements' consistent mass, sleeper and ballast masses); C is positive semi-definite.
  // Eigenvalue bounds relative to the largest eigenvalue: 1e-14 of round-off below zero for C.
  for (const TrackEnds ends : {TrackEnds::SemiInfinite, TrackEnds::Clamped, TrackEnds::Free}) {
    Config config;
    config.track.sleepers = 20;
    config.track.ends = ends;
    config.ballast.shear_stiffness = 78.4e6;
    config.rail.damping_ratio_1 = 0.02;
    config.rail.damping_ratio_2 = 0.05;
    const Track track(config);
    const auto system = testing::assemble(track);
    for (const auto* matrix : {&system.K, &system.M}) {
      const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen{Eigen::MatrixXd(*matrix)};
      EXPECT_GT(eigen.eigenvalues().minCoeff(), 0.0) << "ends " << static_cast<int>(ends);
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> c{Eigen::MatrixXd(system.C)};
    EXPECT_GT(c.eigenvalues().minCoeff(), -1e-14 * c.eigenvalues().maxCoeff());
  }
}

TEST(TrackInput, RejectsWhatTheModelCannotBuild) {
  // sleeper.model = beam builds (its own checks: tests/model_sleeper_beam_test.cpp).
  Config beam;
  beam.sleeper.model = SleeperModel::Beam;
  EXPECT_NO_THROW(Track{beam});
  auto message_of = [](const Config& config) -> std::string {
    try {
      Track track(config);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  Config c;
  c.sleeper.mass = -1.0;
  EXPECT_NE(message_of(c).find("sleeper.mass = -1"), std::string::npos) << message_of(c);
  c = Config{};
  c.track.sleeper_spacing = 0.0;
  EXPECT_NE(message_of(c).find("track.sleeper_spacing = 0"), std::string::npos) << message_of(c);
  c = Config{};
  c.track.sleepers = 1;
  EXPECT_NE(message_of(c).find("track.sleepers = 1"), std::string::npos) << message_of(c);
  c = Config{};
  c.rail.shear_modulus = 0.0;
  EXPECT_NE(message_of(c).find("rail.shear_modulus = 0"), std::string::npos) << message_of(c);
  c.rail.beam = BeamTheory::EulerBernoulli;  // EB does not need the shear modulus
  EXPECT_EQ(message_of(c), "");
  c = Config{};
  c.formation.stiffness = 0.0;  // no series stiffness: no semi-infinite end possible
  EXPECT_NE(message_of(c).find("track.ends = semi-infinite"), std::string::npos) << message_of(c);
  c.track.ends = TrackEnds::Clamped;
  EXPECT_EQ(message_of(c), "");
}

}  // namespace
}  // namespace dati::model
