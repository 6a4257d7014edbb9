// Rail irregularities: the v-shape of the paper's Fig. 8, the cosine dip, sums of sections and the
// factory's error messages.
#include "model/irregularity.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "model/rail_irregularities.hpp"
#include "model/random_profile.hpp"

namespace dati::model {
namespace {

using ::testing::AllOfArray;
using ::testing::HasSubstr;
using ::testing::Matcher;
using ::testing::ThrowsMessage;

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
  std::vector<Matcher<std::string>> pieces{HasSubstr("irregularity.3.type = sine-wave")};
  for (const std::string& word : irregularity_types()) pieces.push_back(HasSubstr(word));
  EXPECT_THAT([] { make_irregularity(section("irregularity.3", "sine-wave", 0.0, 1.0, 1e-3)); },
              ThrowsMessage<std::invalid_argument>(AllOfArray(pieces)));
  EXPECT_EQ(irregularity_types(),
            (std::vector<std::string>{"v-shape", "cosine-dip", "dipped-joint", "bad-weld", "rail-joint-step",
                                      "corrugation", "random", "measured"}));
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

/// The message of make_irregularity(p), which must throw std::invalid_argument.
std::string factory_error(const IrregularityParams& p) {
  try {
    (void)make_irregularity(p);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  ADD_FAILURE() << p.name << " (" << p.type << ") accepted";
  return "";
}

// Each row of the factory beyond the v-shape and the cosine dip builds its class from the section's fields:
// the same values as the class built directly, bit for bit (the same constructor with the same arguments).
TEST(Factory, EveryTypeBuildsItsClassFromTheSectionFields) {
  IrregularityParams p = section("irregularity.1", "dipped-joint", 3.0, 1.2, 0.0);
  p.angle = 0.01;
  p.shape = "cosine";
  const auto joint = make_irregularity(p);
  const DippedJointIrregularity joint_direct(3.0, 1.2, 0.01, RampShape::Cosine);
  EXPECT_EQ(joint->elevation(3.3), joint_direct.elevation(3.3));
  // Closed form: the cosine dip of depth (length / pi) tan(angle / 2) (docs/irregularities.md): a
  // handful of operations on values of order 1, so 1e-18 m (~ulp of 4e-3 m) is the bound.
  EXPECT_NEAR(joint->elevation(3.6), 1.2 / std::numbers::pi * std::tan(0.005), 1e-18);

  p = section("irregularity.2", "bad-weld", 5.0, 0.1, -0.3e-3);
  EXPECT_EQ(make_irregularity(p)->elevation(5.05), BadWeldIrregularity(5.0, 0.1, -0.3e-3).elevation(5.05));

  p = section("irregularity.3", "rail-joint-step", 7.0, 0.02, 0.5e-3);
  p.shape = "linear";
  const auto step = make_irregularity(p);
  EXPECT_EQ(step->elevation(7.01), RailJointStepIrregularity(7.0, 0.02, 0.5e-3).elevation(7.01));
  EXPECT_EQ(step->elevation(100.0), 0.5e-3);

  p = section("irregularity.4", "corrugation", 2.0, 0.0, 0.0);
  p.end = 4.0;
  p.wavelength = 0.05;
  p.amplitude = 30e-6;
  const auto corrugation = make_irregularity(p);
  EXPECT_EQ(corrugation->elevation(3.0123), CorrugationIrregularity(2.0, 4.0, 0.05, 30e-6).elevation(3.0123));
  EXPECT_EQ(corrugation->support_end(), 4.0);

  p = section("irregularity.5", "random", 0.0, 0.0, 0.0);
  p.end = 30.0;
  p.spectrum = "german-low";
  p.harmonics = 200;
  p.seed = 7;
  p.wavelength_min = 2.0;
  const auto random = make_irregularity(p);
  const auto random_direct =
      make_random_profile("irregularity.5", "german-low", 0.0, 30.0, 2.0, std::nullopt, 200, 7, std::nullopt);
  for (double x : {1.0, 12.345, 29.0}) EXPECT_EQ(random->elevation(x), random_direct->elevation(x)) << x;

  p = section("irregularity.6", "measured", 0.0, 0.0, 0.0);
  p.file = "rail.csv";
  p.profile_x = {1.0, 2.0, 4.0};
  p.profile_r = {0.0, 1e-3, 0.0};
  const auto measured = make_irregularity(p);
  EXPECT_EQ(measured->elevation(3.0), 0.5e-3);  // exact: midway between 1e-3 and 0
  EXPECT_EQ(measured->support_begin(), 1.0);
  EXPECT_EQ(measured->support_end(), 4.0);
}

TEST(Factory, EveryTypesErrorsNameTheSectionKeyAndValue) {
  IrregularityParams p = section("irregularity.4", "dipped-joint", 0.0, 1.0, 0.0);
  p.shape = "parabolic";
  EXPECT_NE(factory_error(p).find("irregularity.4.shape = parabolic: unknown word; allowed: linear | cosine"),
            std::string::npos);
  p.shape = "linear";
  p.angle = 4.0;
  EXPECT_NE(factory_error(p).find("irregularity.4.angle = 4: "), std::string::npos);

  p = section("irregularity.5", "corrugation", 2.0, 0.0, 0.0);
  EXPECT_NE(factory_error(p).find("irregularity.5.end"), std::string::npos);  // the track end is io/'s
  p.end = 2.5;
  p.taper = 0.3;
  EXPECT_NE(factory_error(p).find("irregularity.5.taper = 0.3: must be > 0 and <= (end - start)/2 = 0.25"),
            std::string::npos);

  p = section("irregularity.6", "random", 0.0, 0.0, 0.0);
  p.end = 50.0;
  p.spectrum = "fra-7";
  EXPECT_NE(factory_error(p).find("irregularity.6.spectrum = fra-7: unknown word"), std::string::npos);
  p.spectrum = "fra-4";
  p.seed = -1;
  EXPECT_NE(factory_error(p).find("irregularity.6.seed = -1: must be an integer >= 0"), std::string::npos);

  p = section("irregularity.7", "measured", 0.0, 0.0, 0.0);
  EXPECT_NE(factory_error(p).find("irregularity.7.file = \"\": no points read"), std::string::npos);

  p = section("irregularity.8", "rail-joint-step", 1.0, 0.0, 1e-3);
  EXPECT_NE(factory_error(p).find("irregularity.8.length = 0: must be > 0"), std::string::npos);
}

}  // namespace
}  // namespace dati::model
