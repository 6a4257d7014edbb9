// The semi-infinite end elements (docs/model.md, "Ends"), the clamped and free ends they are compared with.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "model/semi_infinite.hpp"
#include "model/track.hpp"
#include "tests/model_testing.hpp"

namespace dati::model {
namespace {

using testing::assemble;
using testing::solve_static;
using testing::winkler_config;

constexpr double kLoad = 100e3;  // N

Eigen::Matrix2d stiffness(const ElementMatrices& e) {
  Eigen::Matrix2d m;
  m << e.K(0, 0), e.K(0, 1), e.K(1, 0), e.K(1, 1);
  return m;
}
Eigen::Matrix2d damping(const ElementMatrices& e) {
  Eigen::Matrix2d m;
  m << e.C(0, 0), e.C(0, 1), e.C(1, 0), e.C(1, 1);
  return m;
}

const EquivalentBeam kBeam{2.1e11 * 3055e-8, 40e6, 60.0};

TEST(SemiInfiniteEnd, NodeBetweenTwoEndsCarriesTheInfiniteBeamDeflection) {
  // One node, the rail continuing to -inf on its left and to +inf on its right: the infinite beam.
  // w = P beta / 2k and theta = 0 exactly (a 2x2 solve of a diagonal matrix: 1e-15 relative).
  const Eigen::Matrix2d k = stiffness(semi_infinite_end(kBeam, EndSide::Left)) +
                            stiffness(semi_infinite_end(kBeam, EndSide::Right));
  const Eigen::Vector2d u = k.ldlt().solve(Eigen::Vector2d(kLoad, 0.0));
  const double beta = foundation_wavenumber(kBeam);
  EXPECT_NEAR(beta, 1.11736, 0.000005);  // the Hetényi reference of model_track_test.cpp
  EXPECT_NEAR(u(0), kLoad * beta / (2.0 * kBeam.foundation_modulus), 1e-15 * u(0));
  EXPECT_EQ(u(1), 0.0);
  EXPECT_NEAR(u(0), 1.3967e-3, 0.00005e-3);
}

TEST(SemiInfiniteEnd, MatricesSignsAndDashpot) {
  const double EI = kBeam.bending_stiffness;
  const double beta = foundation_wavenumber(kBeam);
  const ElementMatrices left = semi_infinite_end(kBeam, EndSide::Left);
  const ElementMatrices right = semi_infinite_end(kBeam, EndSide::Right);
  EXPECT_EQ(left.kind, ElementKind::SemiInfiniteEnd);
  EXPECT_EQ(left.size, 2);
  // K_ww = 4 EI beta^3 = k / beta (round-off of the fourth root: 1e-15 relative).
  EXPECT_NEAR(right.K(0, 0), kBeam.foundation_modulus / beta, 1e-14 * right.K(0, 0));
  EXPECT_EQ(right.K(1, 1), 2.0 * EI * beta);
  EXPECT_GT(right.K(0, 1), 0.0) << "continues to +inf";
  EXPECT_LT(left.K(0, 1), 0.0) << "continues to -inf";
  EXPECT_EQ(left.K(0, 1), -right.K(0, 1));
  EXPECT_EQ(left.K(0, 0), right.K(0, 0));
  // Positive definite: det = EI^2 (8 beta^4 - 4 beta^4) > 0.
  EXPECT_GT(stiffness(right).determinant(), 0.0);
  // Dashpot K_end / omega_0: coupling term sqrt(EI m), positive definite with det = EI m.
  const double omega0 = std::sqrt(kBeam.foundation_modulus / kBeam.mass_per_length);
  EXPECT_NEAR(right.C(0, 1), std::sqrt(EI * kBeam.mass_per_length), 1e-14 * right.C(0, 1));
  EXPECT_NEAR(right.C(0, 0), right.K(0, 0) / omega0, 1e-15 * right.C(0, 0));
  EXPECT_NEAR(damping(right).determinant(), EI * kBeam.mass_per_length, 1e-13 * EI * kBeam.mass_per_length);
  EXPECT_EQ(left.C(0, 1), -right.C(0, 1));
  for (int i = 0; i < 2; ++i) EXPECT_EQ(left.M(i, i), 0.0);
  // Without mass there are no waves to absorb: no dashpot.
  const ElementMatrices massless =
      semi_infinite_end({kBeam.bending_stiffness, kBeam.foundation_modulus, 0.0}, EndSide::Right);
  EXPECT_EQ(damping(massless).norm(), 0.0);
  EXPECT_THROW(semi_infinite_end({kBeam.bending_stiffness, 0.0, 60.0}, EndSide::Left), std::invalid_argument);
}

// The end stiffness against the beam it replaces: a long EB rail on dense supports (the continuous
// foundation), condensed onto the (w, theta) of its first node, is the stiffness of the rail
// continuing to +inf from that node; condensed onto its last node, of the rail continuing to -inf.
// This checks the formula, the signs and the side convention independently of their derivation.
// The lumped support at the condensed node stands for the foundation on both sides of it (length a),
// but only half of it (a/2) lies on the beam: we remove k a / 2 from K_ww. What remains is the
// foundation's lumping error: measured 1.7e-9 / -8.3e-5 / -8.7e-9 relative (ww, w theta, theta theta)
// at a = 0.02 m (beta a = 0.022; the off-diagonal's error is O((beta a)^2) = 5e-4 times 1/6). Bound
// 3e-4.
TEST(SemiInfiniteEnd, EqualsTheCondensedStiffnessOfALongRailOnDenseSupports) {
  const double k = kBeam.foundation_modulus;
  const double a = 0.02;
  Config config = winkler_config(k, a, 751, BeamTheory::EulerBernoulli);  // 15 m = 17 / beta
  config.track.ends = TrackEnds::Free;
  const Track track(config);
  const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(assemble(track).K);
  const EquivalentBeam beam{track.rail_section().bending_stiffness, k, 60.0};
  for (const EndSide side : {EndSide::Right, EndSide::Left}) {
    const std::int64_t node = side == EndSide::Right ? 0 : track.dofs().rail_nodes() - 1;
    const DofIndex w = track.dofs().rail_deflection(node);
    // The condensed stiffness is the inverse of the flexibility block (K^-1) on (w, theta).
    Eigen::MatrixXd unit = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(track.dofs().size()), 2);
    unit(w, 0) = 1.0;
    unit(w + 1, 1) = 1.0;
    const Eigen::MatrixXd x = ldlt.solve(unit);
    Eigen::Matrix2d flexibility;
    flexibility << x(w, 0), x(w, 1), x(w + 1, 0), x(w + 1, 1);
    Eigen::Matrix2d condensed = flexibility.inverse();
    condensed(0, 0) -= 0.5 * k * a;
    const Eigen::Matrix2d exact = stiffness(semi_infinite_end(beam, side));
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j) {
        EXPECT_NEAR(condensed(i, j), exact(i, j), 3e-4 * std::abs(exact(i, j)))
            << (side == EndSide::Right ? "right" : "left") << " (" << i << ", " << j << ")";
      }
  }
}

/// Rail deflection line of the paper's track (Timoshenko, 2 elements per bay) with `sleepers`
/// sleepers under kLoad over its middle sleeper, on the rail nodes of the middle `nodes` nodes.
std::vector<double> middle_deflection_line(std::int64_t sleepers, TrackEnds ends, std::int64_t nodes) {
  Config config;
  config.track.sleepers = sleepers;
  config.track.ends = ends;
  const Track track(config);
  const std::int64_t centre = track.dofs().rail_node_of_sleeper(track.middle_sleeper());
  Eigen::VectorXd f = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(track.dofs().size()));
  f(track.dofs().rail_deflection(centre)) = kLoad;
  const Eigen::VectorXd u = solve_static(track, f);
  std::vector<double> line;
  for (std::int64_t n = centre - nodes / 2; n <= centre + nodes / 2; ++n)
    line.push_back(u(track.dofs().rail_deflection(n)));
  return line;
}

/// max |w_short - w_long| over the short track, relative to the largest deflection.
double line_difference(std::int64_t sleepers, TrackEnds ends) {
  Config config;
  config.track.sleepers = sleepers;
  const std::int64_t nodes = Track(config).dofs().rail_nodes();
  const std::vector<double> shorter = middle_deflection_line(sleepers, ends, nodes);
  const std::vector<double> longer =
      middle_deflection_line(10 * sleepers + 1, TrackEnds::SemiInfinite, nodes);
  double worst = 0.0, peak = 0.0;
  for (std::size_t i = 0; i < shorter.size(); ++i) {
    worst = std::max(worst, std::abs(shorter[i] - longer[i]));
    peak = std::max(peak, std::abs(longer[i]));
  }
  return worst / peak;
}

// A truncated track with semi-infinite ends against a 10x longer one, the paper's track under a
// static load over the middle sleeper. The paper's track has beta = 1.27 1/m: at 40 sleepers the ends
// are 11 m = 14 / beta from the load and even free ends hardly matter (e^-14 ~ 1e-6); at 10 sleepers
// (2.5 m = 3.2 / beta) and 6 (1.4 m) they do. Measured max differences of the deflection line over
// the short track, relative to the peak deflection:
//   40 sleepers: semi-infinite 2.5e-7, clamped 1.7e-6, free 1.3e-6;
//   10 sleepers: semi-infinite 1.3e-2, clamped 3.8e-2, free 7.5e-2;
//    6 sleepers: semi-infinite 1.0e-1, clamped 3.2e-1, free 1.4e-1.
// The residual of the semi-infinite ends: they replace the discrete Timoshenko track beyond the end
// node by a continuous EB beam whose foundation starts at the node, while the node's own support is
// in the finite model too. Condensing a long paper track onto its end node (minus that node's
// support) gives an end stiffness of 0.60 / 0.84 / 0.93 times K_end's (ww, w theta, theta theta)
// entries; docs/model.md discusses it. Bounds: 1e-6 (40), 2e-2 (10), 0.15 (6), and semi-infinite
// at least 2x better than either clamped or free at 40 and 10 sleepers, better than both at 6.
TEST(SemiInfiniteEnd, TruncatedTrackMatchesATenTimesLongerOne) {
  struct Row {
    std::int64_t sleepers;
    double bound;
    double margin;  ///< semi-infinite x margin < clamped and free
  };
  for (const Row row : {Row{40, 1e-6, 2.0}, Row{10, 2e-2, 2.0}, Row{6, 0.15, 1.0}}) {
    const double semi = line_difference(row.sleepers, TrackEnds::SemiInfinite);
    const double clamped = line_difference(row.sleepers, TrackEnds::Clamped);
    const double free = line_difference(row.sleepers, TrackEnds::Free);
    std::printf(
        "truncated track, %lld sleepers: max relative difference semi-infinite %.2e, clamped %.2e, free "
        "%.2e\n",
        static_cast<long long>(row.sleepers), semi, clamped, free);
    EXPECT_LT(semi, row.bound) << row.sleepers;
    EXPECT_LT(row.margin * semi, clamped) << row.sleepers;
    EXPECT_LT(row.margin * semi, free) << row.sleepers;
  }
}

// The clamped end is a penalty: 1e8 x the rail element's largest diagonal stiffness on w and theta.
// Against the exact constraint (end DOFs removed), the solution differs by ~1 / 1e8 relative. Load on
// the first interior rail node, next to the clamp, where the end reactions are largest: measured
// 2.1e-8. Bound 1e-7.
TEST(ClampedEnd, PenaltyReproducesTheExactConstraint) {
  Config config;
  config.track.sleepers = 10;
  config.track.ends = TrackEnds::Clamped;
  const Track clamped(config);
  config.track.ends = TrackEnds::Free;
  const Track free(config);
  const auto n = static_cast<Eigen::Index>(clamped.dofs().size());
  Eigen::VectorXd f = Eigen::VectorXd::Zero(n);
  const std::int64_t load_node = 1;
  f(clamped.dofs().rail_deflection(load_node)) = kLoad;
  const Eigen::VectorXd penalty = solve_static(clamped, f);

  const DofIndex w_last = free.dofs().rail_deflection(free.dofs().rail_nodes() - 1);
  std::vector<Eigen::Index> kept;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (i != 0 && i != 1 && i != w_last && i != w_last + 1) kept.push_back(i);
  }
  const Eigen::MatrixXd K = Eigen::MatrixXd(assemble(free).K);
  const Eigen::VectorXd exact_kept = K(kept, kept).ldlt().solve(f(kept));
  Eigen::VectorXd exact = Eigen::VectorXd::Zero(n);
  exact(kept) = exact_kept;
  const double error = (penalty - exact).lpNorm<Eigen::Infinity>() / exact.lpNorm<Eigen::Infinity>();
  std::printf("clamped end: penalty vs exact constraint, max relative difference %.2e\n", error);
  EXPECT_LT(error, 1e-7);
  EXPECT_GT(error, 0.0) << "a penalty is not exact";
}

/// Newmark (average acceleration) run of a track from rest under a half-sine force pulse of 100 kN
/// peak and duration `pulse` (s) on the rail over the middle sleeper; returns the rail deflection of
/// every rail node of the middle `nodes` nodes at every step. `undamped_ends` removes the end dashpots.
Eigen::MatrixXd pulse_response(const Track& track, double pulse, bool undamped_ends, std::int64_t nodes) {
  testing::SparseSystem s = assemble(track);
  if (undamped_ends) {
    track.for_each_element([&](const ElementView& view) {
      if (view.kind != ElementKind::SemiInfiniteEnd) return;
      const ElementMatrices& e = track.prototype(view.prototype);
      for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2; ++j)
          s.C.coeffRef(view.dofs[static_cast<std::size_t>(i)], view.dofs[static_cast<std::size_t>(j)]) -=
              e.C(i, j);
    });
  }
  const double dt = 5e-5;
  const int steps = 800;  // 40 ms
  const double a0 = 4.0 / (dt * dt), a1 = 2.0 / dt;
  const Eigen::SparseMatrix<double> A = s.K + a0 * s.M + a1 * s.C;
  const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(A);
  const auto n = s.K.rows();
  Eigen::VectorXd u = Eigen::VectorXd::Zero(n), v = u, acc = u, f = u;
  const std::int64_t centre = track.dofs().rail_node_of_sleeper(track.middle_sleeper());
  const DofIndex load = track.dofs().rail_deflection(centre);
  Eigen::MatrixXd out(steps, nodes);
  for (int step = 0; step < steps; ++step) {
    const double t = (step + 1) * dt;
    f.setZero();
    if (t < pulse) f(load) = kLoad * std::sin(std::numbers::pi * t / pulse);
    const Eigen::VectorXd rhs = f + s.M * (a0 * u + (4.0 / dt) * v + acc) + s.C * (a1 * u + v);
    const Eigen::VectorXd next = ldlt.solve(rhs);
    const Eigen::VectorXd next_v = (2.0 / dt) * (next - u) - v;
    acc = a0 * (next - u) - (4.0 / dt) * v - acc;
    u = next;
    v = next_v;
    for (std::int64_t k = 0; k < nodes; ++k)
      out(step, k) = u(track.dofs().rail_deflection(centre - nodes / 2 + k));
  }
  return out;
}

// A pulse travelling to the ends (docs/model.md, "Ends", dynamic): the track's supports made undamped so
// that nothing but the ends can remove the energy, 21 sleepers (11 m) against 401 (220 m; no
// reflection from its ends returns within the 40 ms window). Difference = relative L2 norm of the
// rail deflection over the short track and the window. Measured (pulse 0.5 ms / 2 ms):
//   semi-infinite with dashpot 0.21 / 0.14, semi-infinite without 0.78 / 0.34,
//   clamped 0.79 / 0.35, free 0.80 / 0.34.
// The dashpot removes most of what the undamped end reflects; the rest comes from the sleeper and
// ballast resonators beyond the end, which an end element on (w, theta) cannot represent. Asserted:
// with the dashpot at most 0.3 (0.5 ms) and at most half of each of the other three.
TEST(SemiInfiniteEnd, APulseReflectsFarLessThanFromClampedOrFreeEnds) {
  Config config;
  config.pad.damping = config.ballast.damping = config.formation.damping = 0.0;
  config.track.sleepers = 401;
  const Track reference_track(config);
  config.track.sleepers = 21;
  const Track semi(config);
  const std::int64_t nodes = semi.dofs().rail_nodes();
  config.track.ends = TrackEnds::Clamped;
  const Track clamped(config);
  config.track.ends = TrackEnds::Free;
  const Track free(config);
  for (const double pulse : {0.5e-3, 2e-3}) {
    const Eigen::MatrixXd reference = pulse_response(reference_track, pulse, false, nodes);
    auto difference = [&](const Track& track, bool undamped) {
      return (pulse_response(track, pulse, undamped, nodes) - reference).norm() / reference.norm();
    };
    const double damped = difference(semi, false);
    const double undamped = difference(semi, true);
    const double clamped_error = difference(clamped, false);
    const double free_error = difference(free, false);
    std::printf("pulse %.1f ms: semi-infinite %.3f, without dashpot %.3f, clamped %.3f, free %.3f\n",
                pulse * 1e3, damped, undamped, clamped_error, free_error);
    if (pulse < 1e-3) {
      EXPECT_LT(damped, 0.3);
    }
    EXPECT_LT(damped, 0.5 * undamped) << pulse;
    EXPECT_LT(damped, 0.5 * clamped_error) << pulse;
    EXPECT_LT(damped, 0.5 * free_error) << pulse;
  }
}

}  // namespace
}  // namespace dati::model
