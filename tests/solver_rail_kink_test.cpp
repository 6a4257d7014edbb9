// The massless rail kink's shape (solver/dynamics/rail_kink.hpp) at a node between rail elements of
// unequal length (a track whose sleeper spacing varies): continuous at the node, its slope jumping
// there by exactly the point load's static kink -1 / kappa G A, zero one element away on each side,
// the patch's shape the mean of the point shape over the patch, and the equal-element shape when
// both elements are equal.

#include <gtest/gtest.h>

#include <cmath>

#include "solver/dynamics/rail_kink.hpp"

namespace dati::solver {
namespace {

constexpr double kShear = 2.4e-9;  // 1 / kappa G A, 1/N

TEST(RailKinkShape, BetweenUnequalElementsItIsContinuousAndKinksByTheShearCompliance) {
  const double left = 0.275, right = 0.2;
  const KinkShape shape(left, right, kShear, 0.0);
  const double eps = 1e-9;
  EXPECT_NEAR(shape.value(-eps), shape.value(eps), 1e-8 * shape.value(0.0));
  EXPECT_NEAR(shape.value(0.0), kShear * left * right / (2.0 * (left + right)), 1e-25);
  // Slope jump at the node: phi'(0+) - phi'(0-) = -1 / kappa G A.
  EXPECT_NEAR(shape.slope(eps) - shape.slope(-eps), -kShear, 1e-6 * kShear);
  // Zero from one element away on each side, with a continuous slope there.
  EXPECT_EQ(shape.value(right), 0.0);
  EXPECT_EQ(shape.value(-left), 0.0);
  EXPECT_NEAR(shape.slope(right - eps), 0.0, 1e-6 * kShear);
  EXPECT_NEAR(shape.slope(-left + eps), 0.0, 1e-6 * kShear);
  EXPECT_EQ(shape.reach(), left);
}

TEST(RailKinkShape, ThePatchShapeIsTheMeanOfThePointShapeOverThePatch) {
  const double left = 0.3, right = 0.18, half = 0.07;
  const KinkShape point(left, right, kShear, 0.0), patch(left, right, kShear, half);
  EXPECT_NEAR(patch.reach(), left + half, 1e-15);
  for (const double d : {-0.32, -0.2, -0.05, 0.0, 0.03, 0.1, 0.2, 0.24}) {
    // Midpoint rule over [d - half, d + half]; the kink at 0 is integrable (phi is continuous).
    const int samples = 40000;
    double mean = 0.0;
    for (int s = 0; s < samples; ++s) mean += point.value(d - half + 2.0 * half * (s + 0.5) / samples);
    mean /= samples;
    EXPECT_NEAR(patch.value(d), mean, 1e-8 * point.value(0.0)) << "d = " << d;
    // The patch's slope is the derivative of its value.
    const double h = 1e-7;
    EXPECT_NEAR(patch.slope(d), (patch.value(d + h) - patch.value(d - h)) / (2.0 * h), 1e-5 * kShear)
        << "d = " << d;
  }
}

TEST(RailKinkShape, EqualElementsGiveTheEqualElementShapeExactly) {
  const double length = 0.275, half = 0.05;
  const KinkShape equal(length, kShear, half), general(length, length, kShear, half);
  for (const double d : {-0.3, -0.2, -0.01, 0.0, 0.04, 0.15, 0.31}) {
    EXPECT_NEAR(general.value(d), equal.value(d), 1e-15 * equal.value(0.0)) << d;
    EXPECT_NEAR(general.slope(d), equal.slope(d), 1e-12 * kShear) << d;
  }
}

}  // namespace
}  // namespace dati::solver
