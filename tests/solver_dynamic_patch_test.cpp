// The wheel's contact patch (docs/dynamics.md section 5): a wheel force spread uniformly over a short
// length of rail. Its consistent nodal loads and mean interior compliance (Track::rail_patch,
// model::beam_patch_compliance) must give the exact static mean deflection under the patch whatever
// the rail mesh, and the default patch length is the Hertz chord 2 sqrt(R delta).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "model/beam_element.hpp"
#include "model/contact.hpp"
#include "model/input_rules.hpp"
#include "model/track.hpp"
#include "solver/band_solver.hpp"
#include "solver/dynamic_analysis.hpp"
#include "solver/track_matrix.hpp"
#include "solver_dynamic_testing.hpp"

namespace dati::solver {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr double kLoad = 1e5;  // N

/// Mean rail deflection over the patch at x under kLoad spread over it, by a static solve.
double patch_deflection(const model::Track& track, double x, double half) {
  BandSolver band;
  const TrackMatrixStream stiffness(track, 1.0, 0.0, 0.0);
  band.factorize(stiffness);
  const model::RailPatch patch = track.rail_patch(x, half);
  RhsMatrix rhs = RhsMatrix::Zero(track.dofs().size(), 1);
  for (int k = 0; k < patch.terms; ++k) {
    rhs(patch.dofs[static_cast<std::size_t>(k)], 0) += patch.weights[static_cast<std::size_t>(k)] * kLoad;
  }
  band.solve(rhs);
  double w = patch.interior_compliance * kLoad;
  for (int k = 0; k < patch.terms; ++k)
    w += patch.weights[static_cast<std::size_t>(k)] * rhs(patch.dofs[static_cast<std::size_t>(k)], 0);
  return w;
}

// The Timoshenko rail elements are exact for statics and the patch's pieces are integrated exactly
// (2-point Gauss on the cubic shapes, the closed-form double integral of the interior Green's
// function), so the mean deflection under a patch must not depend on where the element boundaries
// fall: patches inside an element, straddling a mid-span node, straddling the node over a support,
// on 1, 2, 3, 5 and 7 elements per bay. Tolerance 1e-10 relative: the band solves' round-off
// (condition ~1e5, ~1e-12 relative) with margin; a missing or wrong interior term would be off by
// its size, ~3e-3 relative (measured agreement 1e-13).
TEST(RailPatch, MeanDeflectionIsExactWhateverTheMesh) {
  const double half = 0.0071;  // the ICE2's default patch, 14.2 mm
  const double support = 49 * 0.55;
  for (const double x :
       {support + 0.275, support + 0.2751, support + 0.1, support, support + 0.005, support - 0.0068}) {
    double reference = 0.0;
    for (const int per_bay : {1, 2, 3, 5, 7}) {
      model::Config config;
      config.track.elements_per_bay = per_bay;
      const model::Track track(config);
      const double w = patch_deflection(track, x, half);
      if (per_bay == 1) {
        reference = w;
        continue;
      }
      EXPECT_NEAR(w, reference, 1e-10 * reference) << "x " << x << ", " << per_bay << " elements per bay";
    }
  }
}

// A vanishing patch is the point load (RailPoint with its interior compliance), to round-off; a
// patch of 14 mm lowers the mean deflection mostly by the shear cusp's mean, h P / (3 kappa G A) =
// 0.95 um for 100 kN (the term linear in h of model::beam_patch_compliance); the rest is the
// bending curvature under the load (M / EI ~ 3e-3 1/m over a patch of +-7 mm: ~5 %), so the bound
// is 10 % (measured 1.000 um, +5.0 %).
TEST(RailPatch, ShrinksToThePointLoad) {
  model::Config config;
  const model::Track track(config);
  const double x = 49 * 0.55 + 0.1;
  const model::RailPoint point = track.rail_point(x);
  const model::RailPatch zero = track.rail_patch(x, 0.0);
  ASSERT_EQ(zero.terms, 4);
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(zero.dofs[k], point.dofs[k]);
    EXPECT_EQ(zero.weights[k], point.weights[k]);
  }
  EXPECT_EQ(zero.interior_compliance, point.interior_compliance);
  const double tiny = track.rail_patch(x, 1e-7).interior_compliance;
  EXPECT_NEAR(tiny, point.interior_compliance, 1e-6 * point.interior_compliance);
  const double h = 0.0071;
  const double kappa_g_a = track.rail_section().bending_stiffness / track.rail_section().shear_flexibility;
  const double cusp = h * kLoad / (3.0 * kappa_g_a);
  const double drop = patch_deflection(track, x, 0.0) - patch_deflection(track, x, h);
  EXPECT_NEAR(drop, cusp, 0.1 * cusp);
  std::cout << "mean deflection under a 14.2 mm patch " << drop * 1e6 << " um below the point load's (cusp "
            << cusp * 1e6 << " um)\n";
}

// A uniform load over a whole element with both ends held: mean deflection per newton
// L^3 / (720 EI) (Euler-Bernoulli, w = q x^2 (L - x)^2 / 24 EI) plus L / (12 kappa G A) for the shear
// (the symmetric load leaves the moments those of the Euler-Bernoulli beam and adds
// q x (L - x) / 2 kappa G A). Exact polynomial: tolerance 1e-13 relative.
TEST(RailPatch, UniformLoadOverAHeldElement) {
  model::RailParams rail;
  const model::BeamSection timoshenko = model::rail_section(rail);
  rail.beam = model::BeamTheory::EulerBernoulli;
  const model::BeamSection euler = model::rail_section(rail);
  for (const double length : {0.1, 0.275, 0.55}) {
    const double ei = timoshenko.bending_stiffness, kappa_g_a = ei / timoshenko.shear_flexibility;
    const double bending = length * length * length / (720.0 * ei);
    EXPECT_NEAR(model::beam_patch_compliance(euler, length, 0.5 * length, 0.5 * length), bending,
                1e-13 * bending);
    const double both = bending + length / (12.0 * kappa_g_a);
    EXPECT_NEAR(model::beam_patch_compliance(timoshenko, length, 0.5 * length, 0.5 * length), both,
                1e-13 * both);
  }
}

// The default patch: the chord of the wheel pressed into the rail by the mean static wheel load,
// 2 sqrt(R delta) with delta = G P^(2/3), Zhai's G = 4.57 R^-0.149 1e-8 (computed here: 14.2 mm for
// the ICE2's 97.85 kN on R = 0.46 m). A given length is taken as it is; a negative one, or one longer
// than a rail element, is an error naming contact.patch_length.
TEST(ContactPatch, DefaultIsTheHertzChordAndErrorsNameTheKey) {
  model::Config config;
  const double load = 97854.75, radius = config.contact.wheel_radius;
  const double delta = 4.57e-8 * std::pow(radius, -0.149) * std::pow(load, 2.0 / 3.0);
  const double chord = 2.0 * std::sqrt(radius * delta);
  EXPECT_NEAR(model::contact_patch_length(config.contact, load), chord, 1e-12 * chord);
  EXPECT_NEAR(chord, 0.0142, 0.0001);
  const model::Track track(config);
  EXPECT_NEAR(model::contact_patch_half_length(config, track), 0.5 * chord, 1e-9 * chord);
  config.contact.patch_length = 0.0;
  EXPECT_EQ(model::contact_patch_half_length(config, track), 0.0);
  config.contact.patch_length = -0.01;
  EXPECT_THAT([&] { model::contact_patch_length(config.contact, load); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("contact.patch_length = -0.01")));
  config.contact.patch_length.reset();
  config.track.elements_per_bay = 40;  // 13.75 mm elements, shorter than the 14.2 mm patch
  const model::Track fine(config);
  EXPECT_THAT([&] { model::contact_patch_half_length(config, fine); },
              ThrowsMessage<std::invalid_argument>(
                  AllOf(HasSubstr("contact.patch_length"), HasSubstr("exceeds the rail element length"))));
}

}  // namespace
}  // namespace dati::solver
