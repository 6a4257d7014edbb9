#pragma once
// The wheel-rail contact law (paper eq. 8). delta (m) is the compression of the contact,
// delta = z_wheel - z_rail(x) - r(x) (model/conventions.hpp); the force (N) pushes the wheel up and
// the rail down, and is zero when delta <= 0 (loss of contact; re-contact is the same law).
//   hertz:  f = C_H delta^1.5     (C_H in N/m^1.5)
//   linear: f = K_H delta         (K_H in N/m)

#include <cmath>

#include "model/parameters.hpp"

namespace dati::model {

/// Zhai's empirical contact constant G = a R^b * 1e-8 (m/N^(2/3)) turned into the Hertz coefficient
/// C_H = G^-1.5 (N/m^1.5). R: wheel radius, m. The defaults are the conical (new) tread, a = 4.57,
/// b = -0.149; Zhai's worn-tread variant is a = 3.86, b = -0.115 (Zhai's C_H formula).
/// Throws std::invalid_argument when R <= 0.
double zhai_hertz_coefficient(double wheel_radius, double a = 4.57, double b = -0.149);

class ContactLaw {
 public:
  ContactLaw(ContactModel model, double coefficient);

  ContactModel model() const { return model_; }
  /// C_H (N/m^1.5) for Hertz, K_H (N/m) for the linear spring.
  double coefficient() const { return coefficient_; }

  /// f(delta), N; 0 for delta <= 0.
  double force(double delta) const {
    if (delta <= 0.0) return 0.0;
    return model_ == ContactModel::Hertz ? coefficient_ * delta * std::sqrt(delta) : coefficient_ * delta;
  }
  /// df/d delta, N/m; 0 for delta <= 0.
  double stiffness(double delta) const {
    if (delta <= 0.0) return 0.0;
    return model_ == ContactModel::Hertz ? 1.5 * coefficient_ * std::sqrt(delta) : coefficient_;
  }
  /// The potential energy stored at compression delta, J (the integral of f); 0 for delta <= 0.
  double energy(double delta) const {
    if (delta <= 0.0) return 0.0;
    return model_ == ContactModel::Hertz ? 0.4 * coefficient_ * delta * delta * std::sqrt(delta)
                                         : 0.5 * coefficient_ * delta * delta;
  }
  /// The compression that carries force P >= 0 (the inverse law): (P/C_H)^(2/3) or P/K_H, m.
  double compression(double force) const;

 private:
  ContactModel model_;
  double coefficient_;
};

/// The law of [contact]: hertz with hertz_coefficient, or Zhai's C_H from wheel_radius when it is 0;
/// linear with linear_stiffness. Throws std::invalid_argument naming the key for a non-positive value.
ContactLaw make_contact_law(const ContactParams& params);

/// The contact patch length (m) of [contact] patch_length, or when it is empty 2 sqrt(R delta) with
/// R = wheel_radius and delta the Hertz compression (hertz_coefficient, or Zhai's from R) under
/// `wheel_load` (N, the mean static wheel load). Throws std::invalid_argument naming
/// contact.patch_length for a negative or non-finite value.
double contact_patch_length(const ContactParams& params, double wheel_load);

}  // namespace dati::model
