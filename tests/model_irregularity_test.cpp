// Rail irregularities: the v-shape of the paper's Fig. 8, the cosine dip, sums of sections and the
// factory's error messages.
#include "model/irregularity.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace dati::model {
namespace {

IrregularityParams section(const std::string& name, const std::string& type, double start, double length,
                           double depth) {
  IrregularityParams p;
  p.name = name;
  p.type = type;
  p.start = start;
  p.length = length;
  p.depth = depth;
  return p;
}

// Values at chosen points: a few floating-point operations on a depth of a few mm, so the error is a few
// ulps of 3e-3 m (ulp 4e-19 m) amplified by the cancellation in x - start (x ~ 14 m, ulp 2e-15 m
// relative to a 0.6 m length: ~3e-15 of depth). 1e-15 m is far below any physical scale here.
constexpr double kTol = 1e-15;

TEST(VShape, RisesToDepthAtTheMiddleAndBack) {
  const auto v = make_irregularity(section("irregularity.1", "v-shape", 14.0, 0.6, 2e-3));
  EXPECT_EQ(v->elevation(13.9), 0.0);
  EXPECT_EQ(v->elevation(14.0), 0.0);
  EXPECT_NEAR(v->elevation(14.15), 1e-3, kTol);
  EXPECT_NEAR(v->elevation(14.3), 2e-3, kTol);
  EXPECT_NEAR(v->elevation(14.45), 1e-3, kTol);
  EXPECT_NEAR(v->elevation(14.6), 0.0, kTol);
  EXPECT_EQ(v->elevation(14.7), 0.0);
  EXPECT_NEAR(*v->slope(14.1), 2e-3 / 0.3, 1e-13);
  EXPECT_NEAR(*v->slope(14.5), -2e-3 / 0.3, 1e-13);
  EXPECT_EQ(v->support_begin(), 14.0);
  EXPECT_NEAR(v->support_end(), 14.6, 1e-15);
}

TEST(CosineDip, HalfDepthTimesOneMinusCosine) {
  const auto c = make_irregularity(section("irregularity.2", "cosine-dip", 1.0, 0.4, 3e-3));
  for (double x : {1.05, 1.1, 1.2, 1.33}) {
    EXPECT_NEAR(c->elevation(x), 1.5e-3 * (1.0 - std::cos(2.0 * std::numbers::pi * (x - 1.0) / 0.4)), kTol);
    // Slope against a central difference (h = 1e-6 m: truncation ~ r''' h^2/6 ~ 1e-11, round-off
    // ~ eps r / h ~ 1e-12 relative to slopes of ~1e-2).
    const double h = 1e-6;
    EXPECT_NEAR(*c->slope(x), (c->elevation(x + h) - c->elevation(x - h)) / (2 * h), 1e-8);
  }
  EXPECT_NEAR(c->elevation(1.2), 3e-3, kTol);
  EXPECT_EQ(c->elevation(0.99), 0.0);
  EXPECT_EQ(c->elevation(1.41), 0.0);
}

TEST(Profile, SectionsAddUp) {
  const IrregularityProfile profile =
      make_irregularity_profile({section("irregularity.1", "v-shape", 2.0, 1.0, 1e-3),
                                 section("irregularity.2", "cosine-dip", 2.25, 0.5, 2e-3)});
  ASSERT_EQ(profile.size(), 2u);
  // At x = 2.5 both peak: 1 mm + 2 mm.
  EXPECT_NEAR(profile.elevation(2.5), 3e-3, kTol);
  EXPECT_NEAR(profile.elevation(2.25), 0.5e-3, kTol);
  EXPECT_NEAR(*profile.slope(2.4),
              2e-3 + 2e-3 * std::numbers::pi / 0.5 * std::sin(2 * std::numbers::pi * 0.3), 1e-12);
  EXPECT_EQ(profile.elevation(5.0), 0.0);
  EXPECT_TRUE(IrregularityProfile{}.empty());
  EXPECT_EQ(IrregularityProfile{}.elevation(1.0), 0.0);
}

TEST(Factory, UnknownTypeNamesSectionValueAndAllowedWords) {
  try {
    make_irregularity(section("irregularity.3", "sine-wave", 0.0, 1.0, 1e-3));
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("irregularity.3.type = sine-wave"), std::string::npos) << what;
    for (const std::string& word : irregularity_types())
      EXPECT_NE(what.find(word), std::string::npos) << what;
  }
  EXPECT_EQ(irregularity_types(), (std::vector<std::string>{"v-shape", "cosine-dip"}));
}

TEST(Factory, NonPositiveLengthNamesTheKey) {
  try {
    make_irregularity(section("irregularity.7", "cosine-dip", 0.0, 0.0, 1e-3));
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("irregularity.7.length = 0"), std::string::npos) << e.what();
  }
  EXPECT_THROW(make_irregularity(section("irregularity.8", "v-shape", NAN, 1.0, 1e-3)),
               std::invalid_argument);
}

}  // namespace
}  // namespace dati::model
