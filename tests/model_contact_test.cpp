// The Hertz and linear wheel-rail contact laws (paper eq. 8; Zhai's C_H formula).
#include "model/contact.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace dati::model {
namespace {

// VALIDATION §5 quotes the worn-wheel figures to 4 significant digits: half a unit in the last
// digit is a relative 5e-4 (1.140e11: 4.4e-4; 91.6 um to 3 digits: 5.5e-4; 1.637 GN/m: 3e-4).
TEST(Zhai, WornWheelFiguresOfValidation) {
  const double c_h = zhai_hertz_coefficient(0.43, 3.86, -0.115);
  EXPECT_NEAR(c_h, 1.140e11, 0.0005e11);
  const ContactLaw law(ContactModel::Hertz, c_h);
  const double p = 100e3;
  const double delta0 = law.compression(p);
  EXPECT_NEAR(delta0, 91.6e-6, 0.05e-6);
  const double k_h = 1.5 * std::cbrt(c_h * c_h) * std::cbrt(p);
  EXPECT_NEAR(k_h, 1.637e9, 0.0005e9);
  // The law's tangent stiffness at the static compression is that linearised K_H (same formula in
  // other terms; round-off only).
  EXPECT_NEAR(law.stiffness(delta0), k_h, 1e-12 * k_h);
}

TEST(Zhai, ConicalTreadFormulaIsTheDefault) {
  for (double r : {0.3, 0.46, 0.6}) {
    const double g = 4.57 * std::pow(r, -0.149) * 1e-8;
    EXPECT_NEAR(zhai_hertz_coefficient(r), std::pow(g, -1.5), 1e-13 * std::pow(g, -1.5));
  }
  ContactParams params;  // hertz_coefficient = 0 -> from wheel_radius 0.46
  EXPECT_DOUBLE_EQ(make_contact_law(params).coefficient(), zhai_hertz_coefficient(0.46));
  params.hertz_coefficient = 1e11;
  EXPECT_EQ(make_contact_law(params).coefficient(), 1e11);
  EXPECT_THROW(zhai_hertz_coefficient(0.0), std::invalid_argument);
}

TEST(HertzLaw, ForceLossOfContactAndDerivative) {
  const ContactLaw law(ContactModel::Hertz, 9e10);
  EXPECT_EQ(law.force(0.0), 0.0);
  EXPECT_EQ(law.force(-1e-4), 0.0);  // loss of contact: exactly zero, no tension
  EXPECT_EQ(law.stiffness(-1e-4), 0.0);
  EXPECT_EQ(law.energy(-1e-4), 0.0);
  const double delta = 1e-4;
  EXPECT_NEAR(law.force(delta), 9e10 * std::pow(delta, 1.5), 1e-14 * law.force(delta));
  // Central difference with step h = 1e-8: truncation error relative ~ (h/delta)^2 / 8 ~ 1e-9,
  // round-off relative ~ eps delta / h = 2e-12; tolerance 1e-7 relative leaves a wide margin.
  const double h = 1e-8;
  EXPECT_NEAR(law.stiffness(delta), (law.force(delta + h) - law.force(delta - h)) / (2 * h),
              1e-7 * law.stiffness(delta));
  EXPECT_NEAR(law.force(delta), (law.energy(delta + h) - law.energy(delta - h)) / (2 * h),
              1e-7 * law.force(delta));
  // Inverse: compression(force(delta)) = delta (cube roots: round-off only).
  EXPECT_NEAR(law.compression(law.force(delta)), delta, 1e-14);
  EXPECT_EQ(law.compression(0.0), 0.0);
}

TEST(LinearLaw, SpringWithLossOfContact) {
  ContactParams params;
  params.model = ContactModel::Linear;
  const ContactLaw law = make_contact_law(params);
  EXPECT_EQ(law.coefficient(), 2.4e8);
  EXPECT_EQ(law.force(1e-4), 2.4e8 * 1e-4);
  EXPECT_EQ(law.force(-1e-4), 0.0);
  EXPECT_EQ(law.stiffness(1e-4), 2.4e8);
  EXPECT_EQ(law.compression(2.4e4), 2.4e4 / 2.4e8);
  params.linear_stiffness = -1.0;
  try {
    make_contact_law(params);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("contact.linear_stiffness = -1"), std::string::npos) << e.what();
  }
}

TEST(HertzLaw, NegativeCoefficientNamesTheKey) {
  ContactParams params;
  params.hertz_coefficient = -5.0;
  try {
    make_contact_law(params);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("contact.hertz_coefficient = -5"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace dati::model
