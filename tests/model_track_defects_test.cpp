// Track defects (model/track_defects.hpp): a damaged or missing fastening, a softer ballast or formation
// stretch, a rail joint, a hanging sleeper with its unilateral support, and the input checks.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "model/track.hpp"
#include "model/track_defects.hpp"
#include "tests/model_testing.hpp"

namespace dati::model {
namespace {

using testing::assemble;
using testing::solve_static;
using testing::winkler_config;

constexpr double kLoad = 100e3;  // N

/// The paper's track with free ends (every newton goes through the pads), 41 sleepers: the ends are
/// 11 m = 14 / beta from the middle, where the loads are.
Config paper_track() {
  Config config;
  config.track.sleepers = 41;
  config.track.ends = TrackEnds::Free;
  return config;
}

TrackDefectParams defect(TrackDefectType type, std::int64_t sleeper) {
  TrackDefectParams d;
  d.name = "defect.1";
  d.type = type;
  d.sleeper = sleeper;
  return d;
}

Eigen::VectorXd rail_load(const Track& track, double x, double load = kLoad) {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(track.dofs().size()));
  const RailPoint point = track.rail_point(x);
  for (std::size_t k = 0; k < 4; ++k) f(point.dofs[k]) += point.weights[k] * load;
  return f;
}

DofIndex rail_over(const Track& track, std::int64_t sleeper) {
  return track.dofs().rail_deflection(track.dofs().rail_node_of_sleeper(sleeper));
}

double series(double a, double b, double c) {
  return 1.0 / (1.0 / a + 1.0 / b + 1.0 / c);
}

// A missing fastening (pad spring and dashpot removed) at the loaded sleeper. Exact reference: the
// defect removes the support chain's series stiffness K_s from the rail node above it (the sleeper
// and ballast mass hang only on that chain), so by Sherman-Morrison the rail deflection there becomes
// w = P alpha / (1 - dK alpha), alpha = w_intact / P the intact track's flexibility at that node and
// dK the chain stiffness lost (K_s for a missing pad, K_s - K_s(f K_p) for a pad factor f). Both
// sides are solves of the same well-conditioned system: round-off, bound 1e-9 relative.
TEST(Fastening, MissingFasteningRaisesTheRailDeflectionAndLoadsTheNeighbours) {
  const Config intact_config = paper_track();
  const Track intact(intact_config);
  const std::int64_t middle = intact.middle_sleeper();
  const double x = intact.sleeper_x(middle);
  const Eigen::VectorXd u_intact = solve_static(intact, rail_load(intact, x));
  const double w_intact = u_intact(rail_over(intact, middle));
  const double alpha = w_intact / kLoad;
  const double kp = intact_config.pad.stiffness, kb = intact_config.ballast.stiffness,
               kf = intact_config.formation.stiffness;

  for (const double factor : {0.0, 0.5}) {
    Config config = intact_config;
    TrackDefectParams d = defect(TrackDefectType::Fastening, middle);
    d.stiffness_factor = factor;
    d.damping_factor = factor;
    config.defects = {d};
    const Track track(config);
    const Eigen::VectorXd u = solve_static(track, rail_load(track, x));
    ASSERT_EQ(u.size(), u_intact.size()) << "factorization failed";
    const double w = u(rail_over(track, middle));
    const double lost = series(kp, kb, kf) - (factor > 0.0 ? series(factor * kp, kb, kf) : 0.0);
    const double expected = kLoad * alpha / (1.0 - lost * alpha);
    EXPECT_NEAR(w, expected, 1e-9 * expected) << "factor " << factor;
    EXPECT_GT(w, w_intact) << "factor " << factor;
    EXPECT_EQ(track.pad_stiffness(middle), factor * kp);
    EXPECT_EQ(track.pad_damping(middle), factor * intact_config.pad.damping);
    if (factor == 0.0) {
      EXPECT_EQ(track.pad_force(middle, u.data(), nullptr), 0.0);
      // The sleeper still sits on its ballast, and no load reaches it (round-off of the solve).
      EXPECT_NEAR(u(track.dofs().sleeper(middle)), 0.0, 1e-12 * w);
      EXPECT_NEAR(track.ballast_force(middle, u.data(), nullptr), 0.0, 1e-9 * kLoad);
    }
    // The neighbours carry more; the pads still carry the whole load (equilibrium, 1e-9).
    double pads = 0.0;
    for (std::int64_t i = 0; i < config.track.sleepers; ++i) pads += track.pad_force(i, u.data(), nullptr);
    EXPECT_NEAR(pads, kLoad, 1e-9 * kLoad);
    for (const std::int64_t i : {middle - 1, middle + 1}) {
      EXPECT_GT(track.pad_force(i, u.data(), nullptr), intact.pad_force(i, u_intact.data(), nullptr)) << i;
    }
    // Positive definite: the smallest eigenvalue of K stays positive (the sleeper keeps its ballast).
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen{Eigen::MatrixXd(assemble(track).K)};
    EXPECT_GT(eigen.eigenvalues().minCoeff(), 0.0);
    // One more support prototype, shared by nothing else.
    EXPECT_EQ(track.prototypes().size(), intact.prototypes().size() + 1);
  }
}

TEST(Fastening, NeighbourLoadRedistributionTrend) {
  // Missing fastenings on 1, 2, 3 consecutive sleepers under the load: the rail deflection grows with
  // each (monotone), and the first intact neighbour carries more each time.
  const Config base = paper_track();
  const Track intact(base);
  const std::int64_t middle = intact.middle_sleeper();
  double previous_w =
      solve_static(intact, rail_load(intact, intact.sleeper_x(middle)))(rail_over(intact, middle));
  double previous_neighbour = 0.0;
  for (int missing = 1; missing <= 3; ++missing) {
    Config config = base;
    TrackDefectParams d;
    d.type = TrackDefectType::Fastening;
    d.start = intact.sleeper_x(middle);
    d.end = intact.sleeper_x(middle + missing - 1);
    d.stiffness_factor = 0.0;
    d.damping_factor = 0.0;
    config.defects = {d};
    const Track track(config);
    ASSERT_EQ(track.defects().supports.size(), static_cast<std::size_t>(missing));
    const Eigen::VectorXd u = solve_static(track, rail_load(track, track.sleeper_x(middle)));
    const double w = u(rail_over(track, middle));
    const double neighbour = track.pad_force(middle - 1, u.data(), nullptr);
    EXPECT_GT(w, previous_w) << missing;
    EXPECT_GT(neighbour, previous_neighbour) << missing;
    previous_w = w;
    previous_neighbour = neighbour;
    // A range of equal defects is one variant: still one extra support prototype.
    EXPECT_EQ(track.prototypes().size(), intact.prototypes().size() + 1);
  }
}

/// Bitwise comparison of two tracks' element streams and prototypes.
void expect_same_stream(const Track& a, const Track& b) {
  ASSERT_EQ(a.prototypes().size(), b.prototypes().size());
  for (std::size_t id = 0; id < a.prototypes().size(); ++id) {
    EXPECT_EQ(a.prototypes()[id].stiffness, b.prototypes()[id].stiffness) << id;
    EXPECT_EQ(a.prototypes()[id].damping, b.prototypes()[id].damping) << id;
    EXPECT_EQ(a.prototypes()[id].mass, b.prototypes()[id].mass) << id;
  }
  std::vector<ElementView> views;
  a.for_each_element([&](const ElementView& v) { views.push_back(v); });
  std::size_t n = 0;
  b.for_each_element([&](const ElementView& v) {
    ASSERT_LT(n, views.size());
    EXPECT_EQ(v.prototype, views[n].prototype) << n;
    EXPECT_EQ(v.dofs, views[n].dofs) << n;
    ++n;
  });
  EXPECT_EQ(n, views.size());
}

TEST(BallastAndFormation, FactorOneIsBitwiseTheIntactTrack) {
  const Config base = paper_track();
  const Track intact(base);
  const Eigen::VectorXd u_intact = solve_static(intact, rail_load(intact, 11.3));
  for (const TrackDefectType type :
       {TrackDefectType::Ballast, TrackDefectType::Formation, TrackDefectType::Fastening}) {
    Config config = base;
    TrackDefectParams d;
    d.type = type;
    d.start = 8.0;
    d.end = 14.0;
    config.defects = {d};
    const Track track(config);
    expect_same_stream(intact, track);
    const Eigen::VectorXd u = solve_static(track, rail_load(track, 11.3));
    EXPECT_EQ(u, u_intact);
    for (std::int64_t i = 14; i <= 26; ++i) {
      EXPECT_EQ(track.pad_force(i, u.data(), u.data()),
                intact.pad_force(i, u_intact.data(), u_intact.data()));
      EXPECT_EQ(track.ballast_force(i, u.data(), u.data()),
                intact.ballast_force(i, u_intact.data(), u_intact.data()));
    }
  }
}

// A softer ballast (formation) over a stretch long against 1 / beta (here +-5 m = +-6.4 / beta around
// the load, beta = 1.27 1/m) gives nearly the deflection of a track softened everywhere: a support
// change at distance x changes w(0) in proportion to the product of the two influence lines there,
// ~e^(-2 beta x) = 3e-6 at 5 m. Measured -1.1e-6 (ballast), -4.9e-7 (formation). Bound 3e-5.
TEST(BallastAndFormation, ASofterStretchActsLikeASofterTrackUnderTheLoad) {
  const Config base = paper_track();
  const Track intact(base);
  const double x = intact.sleeper_x(intact.middle_sleeper());
  const double w_intact =
      solve_static(intact, rail_load(intact, x))(rail_over(intact, intact.middle_sleeper()));
  for (const TrackDefectType type : {TrackDefectType::Ballast, TrackDefectType::Formation}) {
    Config config = base;
    TrackDefectParams d;
    d.type = type;
    d.start = x - 5.0;
    d.end = x + 5.0;
    d.stiffness_factor = 0.5;
    d.damping_factor = 0.5;
    config.defects = {d};
    const Track stretch(config);
    Config uniform = base;
    (type == TrackDefectType::Ballast ? uniform.ballast.stiffness : uniform.formation.stiffness) *= 0.5;
    const Track softer(uniform);
    const double w =
        solve_static(stretch, rail_load(stretch, x))(rail_over(stretch, stretch.middle_sleeper()));
    const double w_softer =
        solve_static(softer, rail_load(softer, x))(rail_over(softer, softer.middle_sleeper()));
    EXPECT_GT(w, w_intact);
    EXPECT_NEAR(w, w_softer, 3e-5 * w_softer);
    EXPECT_EQ(stretch.prototypes().size(), intact.prototypes().size() + 1) << "one variant for the stretch";
    // The stream keeps its order and the stretch's supports use the new prototype.
    std::int64_t changed = 0;
    stretch.for_each_element([&](const ElementView& v) {
      if (v.kind == ElementKind::Support && v.prototype != 1) ++changed;
    });
    EXPECT_EQ(changed, static_cast<std::int64_t>(stretch.defects().supports.size()));
    EXPECT_EQ(changed, 19);  // sleepers within +-5 m of the middle at 0.55 m spacing: 9 each side + 1
  }
}

// A rail joint: the two rail elements at the node get EI x bending_factor (kappa G A kept). Factor 1
// is bitwise the intact track; a smaller factor raises the deflection at the joint, monotonically.
// The limit factor -> 0 is NOT a hinge: the two soft elements carry neither moment nor (by bending)
// shear, so the rail is cut there and the joint node rests on its own support alone: over a sleeper,
// w -> P / K_s with K_s the series stiffness of the support chain (docs/model.md, "Rail joint").
// Measured at factor 1e-6: w / (P / K_s) - 1 = -2.000e-4 against the estimate -2.001e-4 from the
// soft elements' residual shear stiffness (below); bound 5 % of the estimate (the rest of the rail,
// taken as rigid in the estimate, gives a little).
TEST(RailJoint, FactorOneIsIntactAndASofterJointDeflectsMoreUpToACutRail) {
  const Config base = paper_track();
  const Track intact(base);
  const std::int64_t middle = intact.middle_sleeper();
  const double x = intact.sleeper_x(middle) + 0.5 * intact.sleeper_spacing();  // a joint at mid-bay
  const Eigen::VectorXd u_intact = solve_static(intact, rail_load(intact, x));
  {
    Config config = base;
    TrackDefectParams d;
    d.type = TrackDefectType::RailJoint;
    d.x = x;
    config.defects = {d};
    const Track track(config);
    expect_same_stream(intact, track);
    const Eigen::VectorXd u = solve_static(track, rail_load(track, x));
    EXPECT_EQ(u, u_intact);
    EXPECT_EQ(track.rail_point(x).interior_compliance, intact.rail_point(x).interior_compliance);
  }
  const std::int64_t node = intact.dofs().rail_node_of_sleeper(middle) + 1;  // mid-bay, 2 elements per bay
  double previous = u_intact(intact.dofs().rail_deflection(node));
  for (const double factor : {0.5, 0.2, 0.05}) {
    Config config = base;
    TrackDefectParams d;
    d.type = TrackDefectType::RailJoint;
    d.x = x + 0.1;  // the nearest node is still the mid-bay one (elements 0.275 m)
    d.bending_factor = factor;
    config.defects = {d};
    const Track track(config);
    ASSERT_EQ(track.defects().joints.size(), 1u);
    EXPECT_EQ(track.defects().joints[0].first, node);
    EXPECT_EQ(track.rail_element_section(node - 1).bending_stiffness,
              factor * intact.rail_section().bending_stiffness);
    EXPECT_EQ(track.rail_element_section(node).bending_stiffness,
              factor * intact.rail_section().bending_stiffness);
    EXPECT_EQ(track.rail_element_section(node + 1).bending_stiffness,
              intact.rail_section().bending_stiffness);
    const Eigen::VectorXd u = solve_static(track, rail_load(track, track.rail_node_x(node)));
    const double w = u(track.dofs().rail_deflection(node));
    EXPECT_GT(w, previous) << factor;
    previous = w;
    EXPECT_EQ(track.prototypes().size(), intact.prototypes().size() + 1)
        << "both joint elements share one prototype";
    // rail_point inside a joint element uses the joint's section.
    const RailPoint p = track.rail_point(track.rail_node_x(node) - 0.1);
    EXPECT_EQ(p.weights,
              beam_deflection_shape(track.rail_element_section(p.element), track.element_length(0), p.xi));
  }

  // The limit: a joint over the middle sleeper with factor 1e-6 leaves the node on its support chain.
  Config cut = base;
  TrackDefectParams joint;
  joint.type = TrackDefectType::RailJoint;
  joint.sleeper = middle;
  joint.bending_factor = 1e-6;
  cut.defects = {joint};
  const Track cut_track(cut);
  const double w_cut = solve_static(
      cut_track, rail_load(cut_track, cut_track.sleeper_x(middle)))(rail_over(cut_track, middle));
  const double w_support =
      kLoad / series(base.pad.stiffness, base.ballast.stiffness, base.formation.stiffness);
  // The soft elements' residual shear stiffness 12 f EI / (L^3 (1 + f Phi)) on each side, in
  // parallel with K_s (the rest of the rail is far stiffer): w / w_support - 1 = -2 (12 f EI / L^3) / K_s.
  const BeamSection& soft = cut_track.rail_element_section(cut_track.dofs().rail_node_of_sleeper(middle));
  const double L = cut_track.element_length(0);
  const double residual = 2.0 * 12.0 * soft.bending_stiffness /
                          (L * L * L * (1.0 + shear_parameter(soft, L))) /
                          series(base.pad.stiffness, base.ballast.stiffness, base.formation.stiffness);
  EXPECT_NEAR(w_cut / w_support - 1.0, -residual, 0.05 * residual);
}

/// The static solution with the track's unilateral supports, by solve_unilateral_statics on the
/// factor of the track without their links (one solve for the load, one per support).
struct UnilateralSolution {
  Eigen::VectorXd u;
  UnilateralStatics statics;
};
UnilateralSolution solve_with_unilateral(const Track& track, const Eigen::VectorXd& load) {
  const std::vector<UnilateralSupport> links = track.unilateral_supports();
  const auto system = assemble(track);
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(system.K);
  EXPECT_EQ(ldlt.info(), Eigen::Success);
  const Eigen::VectorXd u_free = ldlt.solve(load);
  const auto n = static_cast<Eigen::Index>(links.size());
  Eigen::MatrixXd responses(load.size(), n);  // K^-1 (e_zb - e_zs): the displacement per newton of link force
  Eigen::VectorXd opening(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    Eigen::VectorXd pair = Eigen::VectorXd::Zero(load.size());
    pair(links[static_cast<std::size_t>(j)].sleeper_dof) = -1.0;
    pair(links[static_cast<std::size_t>(j)].ballast_dof) = 1.0;
    responses.col(j) = ldlt.solve(pair);
    opening(j) = links[static_cast<std::size_t>(j)].opening(u_free.data());
  }
  Eigen::MatrixXd compliance(n, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index l = 0; l < n; ++l) {
      const UnilateralSupport& link = links[static_cast<std::size_t>(j)];
      // Change of z_s - z_b at j per newton at l (the response closes the opening: minus sign).
      compliance(j, l) = -(responses(link.sleeper_dof, l) - responses(link.ballast_dof, l));
    }
  }
  UnilateralSolution solution;
  solution.statics = solve_unilateral_statics(links, compliance, opening);
  solution.u = u_free + responses * solution.statics.forces;
  return solution;
}

TEST(HangingSleeper, ElementsLackTheBallastLinkAndUnilateralSupportsNameIt) {
  Config config = paper_track();
  TrackDefectParams hang = defect(TrackDefectType::HangingSleeper, 20);
  hang.gap = 2e-3;
  TrackDefectParams softer = defect(TrackDefectType::Ballast, 20);
  softer.name = "defect.2";
  softer.stiffness_factor = 0.8;
  softer.damping_factor = 0.5;
  config.defects = {hang, softer};
  const Track track(config);
  const std::vector<UnilateralSupport> links = track.unilateral_supports();
  ASSERT_EQ(links.size(), 1u);
  EXPECT_EQ(links[0].sleeper, 20);
  EXPECT_EQ(links[0].sleeper_dof, track.dofs().sleeper(20));
  EXPECT_EQ(links[0].ballast_dof, track.dofs().ballast(20));
  EXPECT_EQ(links[0].gap, 2e-3);
  EXPECT_EQ(links[0].stiffness, 0.8 * config.ballast.stiffness);
  EXPECT_EQ(links[0].damping, 0.5 * config.ballast.damping);
  track.for_each_element([&](const ElementView& v) {
    if (v.kind != ElementKind::Support) return;
    const ElementMatrices& e = track.prototype(v.prototype);
    if (v.index == 20) {
      EXPECT_EQ(e.K(1, 2), 0.0);
      EXPECT_EQ(e.C(1, 2), 0.0);
      EXPECT_EQ(e.K(1, 1), config.pad.stiffness);
      EXPECT_EQ(e.K(2, 2), config.formation.stiffness);
      EXPECT_EQ(e.C(2, 2), config.formation.damping);
      EXPECT_EQ(e.M(1, 1), config.sleeper.mass);
      EXPECT_EQ(e.M(2, 2), config.ballast.mass);
    } else {
      EXPECT_EQ(e.K(1, 2), -config.ballast.stiffness);
    }
  });
  // The link's law: no force while open, K delta + C delta' once closed.
  std::vector<double> u(static_cast<std::size_t>(track.dofs().size()), 0.0), v = u;
  u[static_cast<std::size_t>(links[0].sleeper_dof)] = 1.5e-3;
  v[static_cast<std::size_t>(links[0].sleeper_dof)] = 0.1;
  EXPECT_EQ(links[0].force(u.data(), v.data()), 0.0);
  EXPECT_EQ(track.ballast_force(20, u.data(), v.data()), 0.0);
  u[static_cast<std::size_t>(links[0].sleeper_dof)] = 3e-3;
  EXPECT_NEAR(links[0].force(u.data(), v.data()), 0.8 * 70e6 * 1e-3 + 0.5 * 180e3 * 0.1, 1e-6);
  EXPECT_EQ(track.ballast_force(20, u.data(), v.data()), links[0].force(u.data(), v.data()));
  EXPECT_TRUE(Track(paper_track()).unilateral_supports().empty());
}

// A hanging sleeper under the load: no ballast force until the gap closes, and the neighbours carry
// more than on the intact track. The load is linear, so the opening under it is s P - gap; the gap
// closes at P* = gap / s. References: with gap 0 the link always closes under the load (the sleeper
// is pushed down onto its ballast), which is the intact track: equal to round-off (1e-9 relative).
TEST(HangingSleeper, CarriesNoForceUntilTheGapClosesAndTheNeighboursCarryMore) {
  const Config base = paper_track();
  const Track intact(base);
  const std::int64_t middle = intact.middle_sleeper();
  const double x = intact.sleeper_x(middle);
  const Eigen::VectorXd u_intact = solve_static(intact, rail_load(intact, x));

  Config config = base;
  TrackDefectParams hang = defect(TrackDefectType::HangingSleeper, middle);
  hang.gap = 0.0;
  config.defects = {hang};
  {
    const Track touching(config);
    const UnilateralSolution s = solve_with_unilateral(touching, rail_load(touching, x));
    EXPECT_GT(s.statics.forces(0), 0.0);
    EXPECT_NEAR((s.u - u_intact).norm(), 0.0, 1e-9 * u_intact.norm());
    EXPECT_NEAR(s.statics.forces(0), intact.ballast_force(middle, u_intact.data(), nullptr), 1e-9 * kLoad);
  }
  // The opening per newton of load with the link open.
  hang.gap = 0.5e-3;
  config.defects = {hang};
  const Track track(config);
  const UnilateralSupport link = track.unilateral_supports().at(0);
  const Eigen::VectorXd u_unit = solve_static(track, rail_load(track, x, 1.0));
  const double per_newton = u_unit(link.sleeper_dof) - u_unit(link.ballast_dof);
  ASSERT_GT(per_newton, 0.0);
  const double closing_load = hang.gap / per_newton;

  const UnilateralSolution below = solve_with_unilateral(track, rail_load(track, x, 0.9 * closing_load));
  EXPECT_EQ(below.statics.forces(0), 0.0);
  EXPECT_EQ(track.ballast_force(middle, below.u.data(), nullptr), 0.0);
  EXPECT_LT(link.opening(below.u.data()), 0.0);
  const Eigen::VectorXd u_intact_below = solve_static(intact, rail_load(intact, x, 0.9 * closing_load));
  for (const std::int64_t i : {middle - 1, middle + 1}) {
    EXPECT_GT(track.ballast_force(i, below.u.data(), nullptr),
              intact.ballast_force(i, u_intact_below.data(), nullptr));
    EXPECT_GT(track.pad_force(i, below.u.data(), nullptr),
              intact.pad_force(i, u_intact_below.data(), nullptr));
  }
  EXPECT_GT(below.u(rail_over(track, middle)), u_intact_below(rail_over(intact, middle)));

  const UnilateralSolution above = solve_with_unilateral(track, rail_load(track, x, 1.1 * closing_load));
  EXPECT_GT(above.statics.forces(0), 0.0);
  // Consistency of the closed link: f = K (z_s - z_b - gap), to round-off (1e-9 of the force).
  EXPECT_NEAR(above.statics.forces(0), link.stiffness * link.opening(above.u.data()),
              1e-9 * above.statics.forces(0));
  EXPECT_EQ(track.ballast_force(middle, above.u.data(), nullptr), link.force(above.u.data(), nullptr));
  // Equilibrium: the ballast forces (the hanging one's through its link) carry the load (1e-9).
  double ballast = 0.0;
  for (std::int64_t i = 0; i < config.track.sleepers; ++i)
    ballast += track.ballast_force(i, above.u.data(), nullptr);
  EXPECT_NEAR(ballast, 1.1 * closing_load, 1e-9 * closing_load);
}

// Two hanging sleepers with different gaps: the active-set solution against an independent one. Once
// the active set is known, a closed link is the intact link preloaded by K gap (pair load +K gap on
// z_s, -K gap on z_b), so the intact track with those loads must give the same displacements; an
// open link is no link. Round-off bound 1e-9.
TEST(HangingSleeper, TwoSupportsActiveSetAgainstTheEquivalentLinearTrack) {
  const Config base = paper_track();
  const std::int64_t middle = Track(base).middle_sleeper();
  Config config = base;
  TrackDefectParams near = defect(TrackDefectType::HangingSleeper, middle);
  near.gap = 0.2e-3;
  TrackDefectParams far = defect(TrackDefectType::HangingSleeper, middle + 1);
  far.name = "defect.2";
  far.gap = 0.1e-3;
  TrackDefectParams farther = defect(TrackDefectType::HangingSleeper, middle + 4);
  farther.name = "defect.3";
  farther.gap = 1e-3;  // stays open
  config.defects = {near, far, farther};
  const Track track(config);
  const double x = track.sleeper_x(middle);
  const UnilateralSolution s = solve_with_unilateral(track, rail_load(track, x));
  const std::vector<UnilateralSupport> links = track.unilateral_supports();
  ASSERT_EQ(links.size(), 3u);
  EXPECT_GT(s.statics.forces(0), 0.0);
  EXPECT_GT(s.statics.forces(1), 0.0);
  EXPECT_EQ(s.statics.forces(2), 0.0);
  EXPECT_LE(links[2].opening(s.u.data()), 0.0);

  // The equivalent linear track: links 0, 1 present (ballast link intact), link 2 absent.
  Config linear = base;
  linear.defects = {farther};
  const Track equivalent(linear);
  Eigen::VectorXd f = rail_load(equivalent, x);
  for (std::size_t j = 0; j < 2; ++j) {
    f(links[j].sleeper_dof) += links[j].stiffness * links[j].gap;
    f(links[j].ballast_dof) -= links[j].stiffness * links[j].gap;
  }
  const UnilateralSolution reference = solve_with_unilateral(equivalent, f);
  EXPECT_EQ(reference.statics.forces(0), 0.0);
  EXPECT_NEAR((reference.u - s.u).norm(), 0.0, 1e-9 * s.u.norm());
}

TEST(TrackDefectInput, EveryValueOutOfRangeNamesItsKeyAndValue) {
  auto message_of = [](const std::vector<TrackDefectParams>& defects) -> std::string {
    Config config = paper_track();
    config.defects = defects;
    try {
      Track track(config);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  auto expect = [&](const std::vector<TrackDefectParams>& defects, const std::string& text) {
    const std::string message = message_of(defects);
    EXPECT_NE(message.find(text), std::string::npos)
        << "expected \"" << text << "\" in \"" << message << "\"";
  };
  TrackDefectParams d = defect(TrackDefectType::Fastening, 5);
  EXPECT_EQ(message_of({d}), "");
  d.stiffness_factor = -1.0;
  expect({d}, "defect.1.stiffness_factor = -1: must be a finite value >= 0");
  d = defect(TrackDefectType::Ballast, 5);
  d.damping_factor = -0.5;
  expect({d}, "defect.1.damping_factor = -0.5");
  d = defect(TrackDefectType::Formation, 5);
  d.stiffness_factor = std::nan("");
  expect({d}, "defect.1.stiffness_factor = nan");
  d = defect(TrackDefectType::HangingSleeper, 5);
  d.gap = -1e-3;
  expect({d}, "defect.1.gap = -0.001");
  d = defect(TrackDefectType::Fastening, 41);
  expect({d}, "defect.1.sleeper = 41: must lie in [0, 40]");
  d = defect(TrackDefectType::Fastening, -1);
  expect({d}, "defect.1.sleeper = -1");
  d = defect(TrackDefectType::Fastening, 5);
  d.start = 1.0;
  d.end = 2.0;
  expect({d}, "defect.1.sleeper = 5: give either the sleeper or a range");
  d.sleeper.reset();
  d.end.reset();
  expect({d}, "defect.1.start = 1: needs defect.1.end too");
  d.end = 0.5;
  expect({d}, "defect.1.end = 0.5: must be finite and >= defect.1.start = 1");
  d.start = 1.2;
  d.end = 1.5;  // between sleepers 2 (1.1 m) and 3 (1.65 m)
  expect({d}, "contains no sleeper");
  d = TrackDefectParams{};
  d.name = "defect.7";
  expect({d}, "defect.7.type = fastening: give defect.7.sleeper or defect.7.start and defect.7.end");
  d.x = 3.0;
  expect({d}, "defect.7.x = 3: only a rail-joint is located by x");
  d = TrackDefectParams{};
  d.type = TrackDefectType::RailJoint;
  expect({d}, "defect.1.type = rail-joint: give defect.1.x (m) or defect.1.sleeper");
  d.x = -1.0;
  expect({d}, "defect.1.x = -1: must lie on the track, [0, 22] m");
  d.x = 3.0;
  d.bending_factor = 0.0;
  expect({d}, "defect.1.bending_factor = 0: must lie in (0, 1]");
  d.bending_factor = 1.5;
  expect({d}, "defect.1.bending_factor = 1.5");
  d.bending_factor = 0.5;
  d.start = 1.0;
  expect({d}, "defect.1.start = 1: a rail-joint is located by defect.1.x or defect.1.sleeper");
  d.start.reset();
  d.sleeper = 3;
  expect({d}, "defect.1.sleeper = 3: give either the sleeper or x");
  // Two gaps on one sleeper; a hanging sleeper without its fastening (nothing holds the sleeper).
  TrackDefectParams a = defect(TrackDefectType::HangingSleeper, 5), b = a;
  b.name = "defect.2";
  expect({a, b}, "defect.2.gap = 0: sleeper 5 already hangs");
  b = defect(TrackDefectType::Fastening, 5);
  b.stiffness_factor = 0.0;
  expect({a, b}, "track defects at sleeper 5 leave its sleeper without stiffness");
  // A rigid sleeper on neither pad nor ballast; a ballast mass on neither ballast nor formation.
  a = defect(TrackDefectType::Ballast, 5);
  a.stiffness_factor = 0.0;
  expect({a, b}, "leave its sleeper without stiffness");
  b = defect(TrackDefectType::Formation, 5);
  b.stiffness_factor = 0.0;
  expect({a, b}, "leave its ballast mass without stiffness");
  // A hanging sleeper needs sleeper.model = rigid.
  Config beam = paper_track();
  beam.sleeper.model = SleeperModel::Beam;
  beam.defects = {defect(TrackDefectType::HangingSleeper, 5)};
  try {
    Track track(beam);
    ADD_FAILURE() << "a hanging beam sleeper must throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "defect.1.type = hanging-sleeper: not available with sleeper.model = beam"),
              std::string::npos)
        << e.what();
  }
  // The beam sleeper takes the other support defects: its foundation is the ballast link.
  beam.defects = {defect(TrackDefectType::Ballast, 5)};
  beam.defects[0].stiffness_factor = 0.5;
  const Track softened(beam);
  beam.defects.clear();
  const Track intact(beam);
  EXPECT_EQ(softened.prototypes().size(), intact.prototypes().size() + 3);  // the 3 sleeper elements change
}

}  // namespace
}  // namespace dati::model
