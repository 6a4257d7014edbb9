// The flexible sleeper (paper §3.3): the sleeper beam element on its visco-elastic foundation against
// the paper's eq. (5), free-free bending and Hetényi's semi-infinite beam, the symmetric half sleeper
// against the whole one, the track with beam sleepers against the rigid sleeper, and input checks.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "model/sleeper_beam.hpp"
#include "model/track.hpp"
#include "tests/model_testing.hpp"

namespace dati::model {
namespace {

using testing::solve_static;

constexpr double kLoad = 100e3;  // N

/// An Euler-Bernoulli section (no shear flexibility, no rotary inertia).
BeamSection eb_section(double EI, double mass_per_length) {
  BeamSection s;
  s.bending_stiffness = EI;
  s.mass_per_length = mass_per_length;
  return s;
}

/// A dense beam of `elements` equal elements over `length` on the foundation k, c, assembled from
/// sleeper_beam_element with the ballast DOF held (ground): DOFs (w_j, theta_j) per node, j = 0 ..
/// elements; with hold_last_rotation the last node's theta is not a DOF (symmetry at the centre).
struct DenseBeam {
  Eigen::MatrixXd K, M;
  int dofs = 0;
};
DenseBeam dense_beam(const BeamSection& section, double length, int elements, double k,
                     bool hold_last_rotation) {
  DenseBeam beam;
  const int nodes = elements + 1;
  beam.dofs = 2 * nodes - (hold_last_rotation ? 1 : 0);
  beam.K = Eigen::MatrixXd::Zero(beam.dofs, beam.dofs);
  beam.M = Eigen::MatrixXd::Zero(beam.dofs, beam.dofs);
  const double l = length / elements;
  for (int e = 0; e < elements; ++e) {
    const bool centre = hold_last_rotation && e + 1 == elements;
    const ElementMatrices m = sleeper_beam_element(section, l, k, 0.0, centre);
    const int beam_dofs = m.size - 1;  // the last local DOF is z_b, held
    for (int a = 0; a < beam_dofs; ++a) {
      for (int b = 0; b < beam_dofs; ++b) {
        beam.K(2 * e + a, 2 * e + b) += m.K(a, b);
        beam.M(2 * e + a, 2 * e + b) += m.M(a, b);
      }
    }
  }
  return beam;
}

/// Generalized eigenvalues of (K, M), ascending, as frequencies in Hz (negative round-off -> 0).
std::vector<double> frequencies_hz(const Eigen::MatrixXd& K, const Eigen::MatrixXd& M) {
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> eigen(K, M);
  std::vector<double> f;
  for (Eigen::Index i = 0; i < eigen.eigenvalues().size(); ++i) {
    f.push_back(std::sqrt(std::max(eigen.eigenvalues()(i), 0.0)) / (2.0 * std::numbers::pi));
  }
  return f;
}

TEST(SleeperBeamElement, FoundationMatrixIsThePapersEquation5ForAnEulerBernoulliSection) {
  const double k = 53.8e6, l = 0.45;
  const std::array<double, 16> kff = foundation_matrix(eb_section(7.1e6, 120.0), l, k);
  const double expected[4][4] = {
      {13 * k * l / 35, 11 * k * l * l / 210, 9 * k * l / 70, -13 * k * l * l / 420},
      {11 * k * l * l / 210, k * l * l * l / 105, 13 * k * l * l / 420, -k * l * l * l / 140},
      {9 * k * l / 70, 13 * k * l * l / 420, 13 * k * l / 35, -11 * k * l * l / 210},
      {-13 * k * l * l / 420, -k * l * l * l / 140, -11 * k * l * l / 210, k * l * l * l / 105}};
  // Both are the same rationals evaluated in a different order: a few ulps (1e-15 relative).
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      EXPECT_NEAR(kff[static_cast<std::size_t>(i + 4 * j)], expected[i][j], 1e-15 * std::abs(expected[i][j]))
          << i << ", " << j;
    }
  }
}

TEST(SleeperBeamElement, TimoshenkoFoundationMatrixIsTheIntegralOfTheElementsShapes) {
  // A deep section (Phi = 2.9 on a 0.2 m element, like the sleeper's): k int N_w^T N_w dy by 4-point
  // Gauss (exact for the degree-6 products of cubic shapes) against foundation_matrix; and the
  // coupling to z_b, k int N_w dy = k l (1/2, l/12, 1/2, -l/12). Round-off bound 1e-13 relative.
  SleeperParams sleeper;
  const BeamSection section = sleeper_section(sleeper, 0.214, 0.23);
  const double l = 0.2, k = 53.8e6;
  ASSERT_GT(shear_parameter(section, l), 2.0);
  const double gauss_x[4] = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563,
                             0.8611363115940526};
  const double gauss_w[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461, 0.3478548451374538};
  double integral[4][4] = {}, coupling[4] = {};
  for (int q = 0; q < 4; ++q) {
    const double xi = 0.5 * (1.0 + gauss_x[q]);
    const std::array<double, 4> n = beam_deflection_shape(section, l, xi);
    for (int i = 0; i < 4; ++i) {
      coupling[i] += 0.5 * gauss_w[q] * l * k * n[static_cast<std::size_t>(i)];
      for (int j = 0; j < 4; ++j) {
        integral[i][j] +=
            0.5 * gauss_w[q] * l * k * n[static_cast<std::size_t>(i)] * n[static_cast<std::size_t>(j)];
      }
    }
  }
  const std::array<double, 16> kff = foundation_matrix(section, l, k);
  const ElementMatrices e = sleeper_beam_element(section, l, k, 0.0, false);
  const ElementMatrices beam = beam_element(section, l);
  const double scale = k * l;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      EXPECT_NEAR(kff[static_cast<std::size_t>(i + 4 * j)], integral[i][j], 1e-13 * scale);
      EXPECT_EQ(e.K(i, j), beam.K(i, j) + kff[static_cast<std::size_t>(i + 4 * j)]);
      EXPECT_EQ(e.M(i, j), beam.M(i, j));
    }
    EXPECT_NEAR(-e.K(4, i), coupling[i], 1e-13 * scale);
  }
  EXPECT_NEAR(coupling[1], k * l * l / 12, 1e-13 * scale);
  EXPECT_EQ(e.K(4, 4), k * l);
}

TEST(SleeperBeamElement, SymmetricWithOneRigidModeAndACentreElementWithoutItsRotation) {
  SleeperParams sleeper;
  const BeamSection section = sleeper_section(sleeper, 0.214, 0.23);
  const double k = 53.8e6, c = 138e3, l = 0.5;
  for (const bool centre : {false, true}) {
    const ElementMatrices e = sleeper_beam_element(section, l, k, c, centre);
    EXPECT_EQ(e.kind, ElementKind::SleeperBeam);
    ASSERT_EQ(e.size, centre ? 4 : 5);
    Eigen::MatrixXd K(e.size, e.size), C(e.size, e.size), M(e.size, e.size);
    for (int i = 0; i < e.size; ++i) {
      for (int j = 0; j < e.size; ++j) {
        EXPECT_EQ(e.K(i, j), e.K(j, i));
        EXPECT_EQ(e.C(i, j), e.C(j, i));
        EXPECT_EQ(e.M(i, j), e.M(j, i));
        K(i, j) = e.K(i, j);
        C(i, j) = e.C(i, j);
        M(i, j) = e.M(i, j);
      }
    }
    // The whole element moving with the ballast (w = z_b, theta = 0) stores no energy: one zero
    // eigenvalue, the next well clear of round-off (bounds relative to the largest eigenvalue).
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(K);
    const double top = eigen.eigenvalues().maxCoeff();
    EXPECT_LT(std::abs(eigen.eigenvalues()(0)), 1e-13 * top) << "centre " << centre;
    EXPECT_GT(eigen.eigenvalues()(1), 1e-6 * top) << "centre " << centre;
    Eigen::VectorXd translation = Eigen::VectorXd::Zero(e.size);
    translation(0) = translation(2) = translation(e.size - 1) = 1.0;  // w1, w2, z_b
    EXPECT_LT((K * translation).norm(), 1e-13 * top);
    EXPECT_LT((C * translation).norm(), 1e-13 * c * l);
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> damping(C);
    EXPECT_GT(damping.eigenvalues().minCoeff(), -1e-13 * damping.eigenvalues().maxCoeff());
    // The mass of a rigid translation of the beam is rho A l (z_b carries none).
    Eigen::VectorXd beam_translation = translation;
    beam_translation(e.size - 1) = 0.0;
    EXPECT_NEAR(beam_translation.dot(M * beam_translation), section.mass_per_length * l,
                1e-13 * section.mass_per_length * l);
  }
}

// Free-free bending of the whole sleeper (no foundation): the first symmetric mode of a uniform
// Euler-Bernoulli beam of length L has (beta L) = 4.730041 (7 digits: 4e-8 on the frequency),
// omega = (beta L)^2 sqrt(EI / (rho A L^4)). The half model with the centre rotation held has the
// same symmetric modes; its first non-zero frequency is this one. The cubic element converges as
// h^4: measured +8.05e-5 with 4 elements per half, +5.13e-6 with 8 (ratio 15.7). Bounds: 1e-5 at 8
// elements, and a ratio above 12 (order > 3.5). The whole 16-element beam has the same mode to
// round-off (1e-9 relative).
TEST(SleeperBeamElement, FreeFreeFirstBendingFrequencyMatchesTheAnalyticBeam) {
  const double EI = 7.14e6, rho_a = 123.0, half = 1.3;
  const BeamSection section = eb_section(EI, rho_a);
  const double L = 2.0 * half;
  const double analytic =
      4.730041 * 4.730041 * std::sqrt(EI / (rho_a * std::pow(L, 4))) / (2.0 * std::numbers::pi);
  double error[2] = {};
  double f_first = 0.0;
  for (int refine = 0; refine < 2; ++refine) {
    const DenseBeam half_beam = dense_beam(section, half, 4 << refine, 0.0, true);
    const std::vector<double> f_half = frequencies_hz(half_beam.K, half_beam.M);
    EXPECT_LT(f_half[0], 1e-3 * analytic) << "one rigid mode (translation) in the half model";
    error[refine] = f_half[1] / analytic - 1.0;
    f_first = f_half[1];
  }
  EXPECT_LT(std::abs(error[1]), 1e-5);
  EXPECT_GT(error[0] / error[1], 12.0);
  const DenseBeam whole = dense_beam(section, L, 16, 0.0, false);
  const std::vector<double> f_whole = frequencies_hz(whole.K, whole.M);
  EXPECT_LT(f_whole[1], 1e-3 * analytic) << "two rigid modes (translation, rotation) in the whole beam";
  EXPECT_NEAR(f_whole[2], f_first, 1e-9 * analytic);
}

// Hetényi: a semi-infinite Euler-Bernoulli beam on a Winkler foundation k loaded by P at its end
// has w(0) = 2 P beta / k and w'(0) = -2 P beta^2 / k, beta = (k / 4EI)^(1/4). A 12 m beam
// (beta L = 14: the far end changes w(0) by ~e^-14) of 0.05 m elements (beta h = 0.06; the
// consistent foundation's error is O((beta h)^4), 1e-5 at most). Measured: w(0) -4.9e-8,
// theta(0) -3.3e-8 relative. Bounds 1e-6.
TEST(SleeperBeamElement, EndLoadOnALongBeamMatchesHetenyisSemiInfiniteBeam) {
  const double EI = 7.14e6, k = 53.8e6;
  const double beta = std::pow(k / (4.0 * EI), 0.25);
  const DenseBeam beam = dense_beam(eb_section(EI, 0.0), 12.0, 240, k, false);
  Eigen::VectorXd f = Eigen::VectorXd::Zero(beam.dofs);
  f(0) = kLoad;
  const Eigen::VectorXd u = beam.K.ldlt().solve(f);
  const double w0 = 2.0 * kLoad * beta / k;
  const double theta0 = -2.0 * kLoad * beta * beta / k;
  EXPECT_NEAR(u(0), w0, 1e-6 * w0);
  EXPECT_NEAR(u(1), theta0, 1e-6 * std::abs(theta0));
}

TEST(SleeperBeamMesh, NodesAtTheRailSeatAndTheCentrePartAndTheFoundationOfTheRigidSleeper) {
  SleeperParams sleeper;  // B70-like defaults: 1.3 m, rail seat 0.5 m, centre part 0.35 m, 3 elements
  const BallastParams ballast;
  const SleeperBeamMesh mesh = sleeper_beam_mesh(sleeper, ballast);
  ASSERT_EQ(mesh.elements(), 3);
  const double nodes[4] = {0.0, 0.5, 0.95, 1.3};  // 0.95 = 1.3 - 0.35 to round-off
  for (std::size_t j = 0; j < 4; ++j) EXPECT_NEAR(mesh.nodes[j], nodes[j], 1e-15);
  EXPECT_EQ(mesh.rail_seat_node, 1);
  // The derived foundation carries ballast.stiffness / damping in all (to round-off).
  EXPECT_NEAR(mesh.total_foundation_stiffness(), ballast.stiffness, 1e-12 * ballast.stiffness);
  EXPECT_NEAR(mesh.total_foundation_damping(), ballast.damping, 1e-12 * ballast.damping);
  // Sections: 0.214 x 0.23 outside the centre part, 0.175 x 0.20 in it; rho 2500: the half sleeper
  // weighs 2500 (0.214 * 0.23 * 0.95 + 0.175 * 0.20 * 0.35) = 147.5 kg (B70: about 280-300 kg whole).
  EXPECT_NEAR(mesh.mass(), 2500.0 * (0.214 * 0.23 * 0.95 + 0.175 * 0.20 * 0.35), 1e-9);
  EXPECT_NEAR(mesh.sections[0].bending_stiffness, 38e9 * 0.23 * std::pow(0.214, 3) / 12.0, 1e-6);
  EXPECT_NEAR(mesh.sections[2].bending_stiffness, 38e9 * 0.20 * std::pow(0.175, 3) / 12.0, 1e-6);

  // A softer centre: the factor applies to the last element only; the total still equals K_b.
  sleeper.centre_factor = 0.5;
  sleeper.elements = 7;
  const SleeperBeamMesh soft = sleeper_beam_mesh(sleeper, ballast);
  ASSERT_EQ(soft.elements(), 7);
  EXPECT_NEAR(soft.total_foundation_stiffness(), ballast.stiffness, 1e-12 * ballast.stiffness);
  int centre_elements = 0;
  for (int e = 0; e < soft.elements(); ++e) {
    const double middle =
        0.5 * (soft.nodes[static_cast<std::size_t>(e)] + soft.nodes[static_cast<std::size_t>(e) + 1]);
    const bool centre = middle > 0.95;
    centre_elements += centre;
    EXPECT_EQ(soft.foundation_stiffness[static_cast<std::size_t>(e)],
              centre ? 0.5 * soft.foundation_stiffness[0] : soft.foundation_stiffness[0]);
  }
  EXPECT_GE(centre_elements, 1);
  EXPECT_EQ(soft.nodes[static_cast<std::size_t>(soft.rail_seat_node)], 0.5);
  for (std::size_t j = 1; j < soft.nodes.size(); ++j) EXPECT_GT(soft.nodes[j], soft.nodes[j - 1]);

  // The layout: 2 n + 1 DOFs, k = 0 the rail seat, no centre rotation.
  const SleeperBeamLayout layout = sleeper_beam_layout(mesh);
  EXPECT_EQ(layout.dofs, 7);
  EXPECT_EQ(layout.deflection[1], 0);
  EXPECT_EQ(layout.rotation[3], -1);
  const std::vector<std::string> names = sleeper_dof_names(mesh, layout);
  EXPECT_EQ(names[0], "rail seat deflection (y = 0.5 m)");
  EXPECT_EQ(names[1], "node 0 deflection (y = 0 m)");
  EXPECT_EQ(names[static_cast<std::size_t>(layout.deflection[3])], "node 3 deflection (y = 1.3 m)");
}

// The symmetric half sleeper (centre rotation held) against the whole sleeper loaded at both rail
// seats: the same deflections (static, the same element matrices mirrored): round-off, 1e-10.
TEST(SleeperBeamMesh, HalfSleeperWithTheCentreRotationHeldEqualsTheWholeSleeperUnderSymmetricLoad) {
  SleeperParams sleeper;
  sleeper.elements = 6;
  const SleeperBeamMesh mesh = sleeper_beam_mesh(sleeper, BallastParams{});
  const SleeperBeamLayout layout = sleeper_beam_layout(mesh);
  const int n = mesh.elements();
  // Half: local sleeper DOFs, foundation to the ground (z_b held).
  Eigen::MatrixXd half = Eigen::MatrixXd::Zero(layout.dofs, layout.dofs);
  // Whole: nodes 0 .. 2n (mirror image), DOFs (w, theta) each.
  const int whole_dofs = 2 * (2 * n + 1);
  Eigen::MatrixXd whole = Eigen::MatrixXd::Zero(whole_dofs, whole_dofs);
  for (int e = 0; e < n; ++e) {
    const auto ue = static_cast<std::size_t>(e);
    const bool centre = e + 1 == n;
    const ElementMatrices m = sleeper_beam_element(mesh.sections[ue], mesh.element_length(e),
                                                   mesh.foundation_stiffness[ue], 0.0, centre);
    const int local[4] = {layout.deflection[ue], layout.rotation[ue], layout.deflection[ue + 1],
                          layout.rotation[ue + 1]};
    std::vector<int> map;
    for (const int k : local) {
      if (k >= 0) map.push_back(k);
    }
    for (std::size_t a = 0; a < map.size(); ++a) {
      for (std::size_t b = 0; b < map.size(); ++b)
        half(map[a], map[b]) += m.K(static_cast<int>(a), static_cast<int>(b));
    }
    const ElementMatrices full = sleeper_beam_element(mesh.sections[ue], mesh.element_length(e),
                                                      mesh.foundation_stiffness[ue], 0.0, false);
    // Left half: element e between nodes e, e+1. Right half: its mirror image between nodes
    // 2n-e-1 and 2n-e, the same uniform element in its own left-to-right coordinates.
    const int left[4] = {2 * e, 2 * e + 1, 2 * e + 2, 2 * e + 3};
    const int mirror = 2 * n - e - 1;  // the mirrored element's left node
    const int right[4] = {2 * mirror, 2 * mirror + 1, 2 * mirror + 2, 2 * mirror + 3};
    for (int a = 0; a < 4; ++a) {
      for (int b = 0; b < 4; ++b) {
        whole(left[a], left[b]) += full.K(a, b);
        whole(right[a], right[b]) += full.K(a, b);
      }
    }
  }
  Eigen::VectorXd f_half = Eigen::VectorXd::Zero(layout.dofs);
  f_half(0) = kLoad;
  const Eigen::VectorXd u_half = half.ldlt().solve(f_half);
  Eigen::VectorXd f_whole = Eigen::VectorXd::Zero(whole_dofs);
  const int seat = mesh.rail_seat_node;
  f_whole(2 * seat) = f_whole(2 * (2 * n - seat)) = kLoad;
  const Eigen::VectorXd u_whole = whole.ldlt().solve(f_whole);
  for (int j = 0; j <= n; ++j) {
    const auto uj = static_cast<std::size_t>(j);
    EXPECT_NEAR(u_half(layout.deflection[uj]), u_whole(2 * j), 1e-10 * u_half(0)) << "node " << j;
    EXPECT_NEAR(u_whole(2 * j), u_whole(2 * (2 * n - j)), 1e-10 * u_half(0));
    if (layout.rotation[uj] >= 0) {
      EXPECT_NEAR(u_half(layout.rotation[uj]), u_whole(2 * j + 1), 1e-10 * u_half(0));
    }
  }
  EXPECT_NEAR(u_whole(2 * n + 1), 0.0, 1e-12 * u_half(0)) << "the centre rotation vanishes by symmetry";
}

/// The paper's track (semi-infinite ends), 41 sleepers, with the given sleeper model.
Config track_config(SleeperModel model) {
  Config config;
  config.track.sleepers = 41;
  config.sleeper.model = model;
  return config;
}

Eigen::VectorXd load_over(const Track& track, std::int64_t sleeper) {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(track.dofs().size()));
  f(track.dofs().rail_deflection(track.dofs().rail_node_of_sleeper(sleeper))) = kLoad;
  return solve_static(track, f);
}

// A sleeper beam far stiffer than its foundation moves as a rigid body: the track then equals the
// rigid sleeper's with the ballast spring = the whole foundation (= ballast.stiffness, derived).
// With E x 1e6 the sleeper's own compliance is 1e-6 of the B70's (whose flexibility adds 5.2 % to
// the rail seat's deflection and 4.2 % to the rail's, measured below), so it adds ~5e-8; bound
// 1e-6 relative on the deflections and the forces (measured 6.6e-8 rail, 8.3e-8 sleeper).
TEST(TrackWithBeamSleepers, AVeryStiffSleeperBeamReproducesTheRigidSleeper) {
  const Track rigid(track_config(SleeperModel::Rigid));
  Config stiff_config = track_config(SleeperModel::Beam);
  stiff_config.sleeper.youngs_modulus *= 1e6;
  stiff_config.sleeper.shear_modulus *= 1e6;
  const Track stiff(stiff_config);
  const std::int64_t middle = rigid.middle_sleeper();
  const Eigen::VectorXd u_rigid = load_over(rigid, middle);
  const Eigen::VectorXd u_stiff = load_over(stiff, middle);
  const DofIndex rail_rigid = rigid.dofs().rail_deflection(rigid.dofs().rail_node_of_sleeper(middle));
  const DofIndex rail_stiff = stiff.dofs().rail_deflection(stiff.dofs().rail_node_of_sleeper(middle));
  const double w = u_rigid(rail_rigid);
  EXPECT_NEAR(u_stiff(rail_stiff), w, 1e-6 * w);
  for (std::int64_t i = middle - 3; i <= middle + 3; ++i) {
    EXPECT_NEAR(u_stiff(stiff.dofs().sleeper(i)), u_rigid(rigid.dofs().sleeper(i)), 1e-6 * w);
    EXPECT_NEAR(u_stiff(stiff.dofs().ballast(i)), u_rigid(rigid.dofs().ballast(i)), 1e-6 * w);
    EXPECT_NEAR(stiff.pad_force(i, u_stiff.data(), nullptr), rigid.pad_force(i, u_rigid.data(), nullptr),
                1e-6 * kLoad);
    EXPECT_NEAR(stiff.ballast_force(i, u_stiff.data(), nullptr),
                rigid.ballast_force(i, u_rigid.data(), nullptr), 1e-6 * kLoad);
  }

  // The B70-like sleeper bends: the rail seat goes down further than the rigid sleeper.
  const Track b70(track_config(SleeperModel::Beam));
  const Eigen::VectorXd u_b70 = load_over(b70, middle);
  const double seat_ratio = u_b70(b70.dofs().sleeper(middle)) / u_rigid(rigid.dofs().sleeper(middle));
  const double rail_ratio =
      u_b70(b70.dofs().rail_deflection(b70.dofs().rail_node_of_sleeper(middle))) / u_rigid(rail_rigid);
  EXPECT_GT(seat_ratio, 1.0);
  EXPECT_GT(rail_ratio, 1.0);
}

TEST(TrackWithBeamSleepers, LoadGoesThroughPadsAndFoundationsAndTheMatricesAreDefinite) {
  const Track track(track_config(SleeperModel::Beam));
  EXPECT_TRUE(track.flexible_sleepers());
  EXPECT_EQ(track.sleeper_elements(), 3);
  EXPECT_EQ(track.dofs().sleeper_dofs(), 7);
  const std::int64_t middle = track.middle_sleeper();
  Config free = track_config(SleeperModel::Beam);
  free.track.ends = TrackEnds::Free;
  const Track free_track(free);
  const Eigen::VectorXd u = load_over(free_track, middle);
  // Equilibrium: every newton through the pads and the foundations (round-off of the solve, 1e-9).
  double pads = 0.0, foundations = 0.0;
  for (std::int64_t i = 0; i < free.track.sleepers; ++i) {
    pads += free_track.pad_force(i, u.data(), nullptr);
    foundations += free_track.ballast_force(i, u.data(), nullptr);
  }
  EXPECT_NEAR(pads, kLoad, 1e-9 * kLoad);
  EXPECT_NEAR(foundations, kLoad, 1e-9 * kLoad);
  // The damping force: a unit sleeper velocity everywhere along sleeper 3 (rigid motion) gives the
  // whole foundation's damping, ballast.damping.
  Eigen::VectorXd zero = Eigen::VectorXd::Zero(u.size()), v = zero;
  const SleeperBeamLayout& layout = free_track.sleeper_layout();
  for (std::size_t j = 0; j < layout.deflection.size(); ++j)
    v(free_track.dofs().sleeper_dof(3, layout.deflection[j])) = 1.0;
  EXPECT_NEAR(free_track.ballast_force(3, zero.data(), v.data()), free.ballast.damping,
              1e-9 * free.ballast.damping);

  // K, M positive definite, C semi-definite, all symmetric (20 sleepers, the three kinds of ends).
  for (const TrackEnds ends : {TrackEnds::SemiInfinite, TrackEnds::Clamped, TrackEnds::Free}) {
    Config config = track_config(SleeperModel::Beam);
    config.track.sleepers = 20;
    config.track.ends = ends;
    config.ballast.shear_stiffness = 78.4e6;
    config.sleeper.centre_factor = 0.3;
    const auto system = testing::assemble(Track(config));
    for (const auto* matrix : {&system.K, &system.M}) {
      const Eigen::MatrixXd dense(*matrix);
      EXPECT_EQ((dense - dense.transpose()).norm(), 0.0);
      const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(dense);
      EXPECT_GT(eigen.eigenvalues().minCoeff(), 0.0) << "ends " << static_cast<int>(ends);
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> c{Eigen::MatrixXd(system.C)};
    EXPECT_GT(c.eigenvalues().minCoeff(), -1e-14 * c.eigenvalues().maxCoeff());
  }
}

TEST(SleeperBeamInput, EveryValueOutOfRangeNamesItsKeyAndValue) {
  auto message_of = [](const SleeperParams& sleeper) -> std::string {
    try {
      sleeper_beam_mesh(sleeper, BallastParams{});
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  auto expect = [&](const SleeperParams& sleeper, const std::string& text) {
    const std::string message = message_of(sleeper);
    EXPECT_NE(message.find(text), std::string::npos)
        << "expected \"" << text << "\" in \"" << message << "\"";
  };
  EXPECT_EQ(message_of(SleeperParams{}), "");
  SleeperParams s;
  s.length = 0.0;
  expect(s, "sleeper.length = 0");
  s = {};
  s.rail_seat = 1.0;  // inside the centre part (1.3 - 0.35 = 0.95)
  expect(s, "sleeper.rail_seat = 1");
  s = {};
  s.rail_seat = -0.1;
  expect(s, "sleeper.rail_seat = -0.1");
  s = {};
  s.centre_length = 1.5;
  expect(s, "sleeper.centre_length = 1.5");
  s = {};
  s.elements = 2;  // three segments need three elements
  expect(s, "sleeper.elements = 2");
  s.elements = 201;
  expect(s, "sleeper.elements = 201");
  s = {};
  s.youngs_modulus = -1.0;
  expect(s, "sleeper.youngs_modulus = -1");
  s = {};
  s.shear_modulus = 0.0;
  expect(s, "sleeper.shear_modulus = 0");
  s = {};
  s.shear_coefficient = 0.0;
  expect(s, "sleeper.shear_coefficient = 0");
  s = {};
  s.density = -2500.0;
  expect(s, "sleeper.density = -2500");
  s = {};
  s.height = 0.0;
  expect(s, "sleeper.height = 0");
  s = {};
  s.width = -0.2;
  expect(s, "sleeper.width = -0.2");
  s = {};
  s.centre_height = 0.0;
  expect(s, "sleeper.centre_height = 0");
  s = {};
  s.centre_width = 0.0;
  expect(s, "sleeper.centre_width = 0");
  s = {};
  s.centre_factor = -0.5;
  expect(s, "sleeper.centre_factor = -0.5");
  s = {};
  s.foundation_stiffness = -1.0;
  expect(s, "sleeper.foundation_stiffness = -1");
  s = {};
  s.foundation_damping = -1.0;
  expect(s, "sleeper.foundation_damping = -1");
  s = {};
  s.heights = {0.2, 0.2};
  expect(s, "sleeper.heights has 2 values");
  s.heights = {0.2, 0.0, 0.2};
  expect(s, "sleeper.heights[1] = 0");
  s = {};
  s.widths = {0.2, 0.2, -1.0};
  expect(s, "sleeper.widths[2] = -1");
  s = {};
  s.centre_length = 1.3;  // all of it centre part, rail seat at the end, no foundation there
  s.rail_seat = 0.0;
  s.centre_factor = 0.0;
  expect(s, "leaves no foundation length");  // all centre, factor 0: nothing to spread K_b over
  s.foundation_stiffness = 50e6;
  s.foundation_damping = 100e3;
  EXPECT_EQ(message_of(s), "");

  // Through the Track: the same messages.
  Config config;
  config.sleeper.model = SleeperModel::Beam;
  config.sleeper.length = -1.0;
  EXPECT_THROW(Track{config}, std::invalid_argument);
  // The rigid sleeper reads none of these.
  config.sleeper.model = SleeperModel::Rigid;
  EXPECT_NO_THROW(Track{config});
}

}  // namespace
}  // namespace dati::model
