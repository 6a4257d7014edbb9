#include "model/contact.hpp"

#include "model/input_error.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace dati::model {

double zhai_hertz_coefficient(double wheel_radius, double a, double b) {
  if (!(wheel_radius > 0.0)) {
    throw InputError("contact.wheel_radius", shown_default(wheel_radius), "must be > 0 (m)");
  }
  const double g = a * std::pow(wheel_radius, b) * 1e-8;  // m / N^(2/3)
  return std::pow(g, -1.5);
}

ContactLaw::ContactLaw(ContactModel model, double coefficient) : model_(model), coefficient_(coefficient) {
  if (!(coefficient > 0.0) || !std::isfinite(coefficient)) {
    throw InputError(model == ContactModel::Hertz ? "contact.hertz_coefficient" : "contact.linear_stiffness",
                     shown_default(coefficient), "must be finite and > 0");
  }
}

double ContactLaw::compression(double force) const {
  if (force <= 0.0) return 0.0;
  return model_ == ContactModel::Hertz ? std::cbrt((force / coefficient_) * (force / coefficient_))
                                       : force / coefficient_;
}

ContactLaw make_contact_law(const ContactParams& params) {
  if (params.model == ContactModel::Linear) return ContactLaw(ContactModel::Linear, params.linear_stiffness);
  if (params.hertz_coefficient < 0.0) {
    throw InputError("contact.hertz_coefficient", shown_default(params.hertz_coefficient),
                     "must be > 0 (N/m^1.5), or 0 to derive it from contact.wheel_radius");
  }
  const double c_h =
      params.hertz_coefficient > 0.0 ? params.hertz_coefficient : zhai_hertz_coefficient(params.wheel_radius);
  return ContactLaw(ContactModel::Hertz, c_h);
}

double contact_patch_length(const ContactParams& params, double wheel_load) {
  if (params.patch_length) {
    const double length = *params.patch_length;
    if (!(length >= 0.0) || !std::isfinite(length)) {
      throw InputError("contact.patch_length", shown_default(length),
                       "must be a finite value >= 0 (m; 0 = point load)");
    }
    return length;
  }
  const double c_h =
      params.hertz_coefficient > 0.0 ? params.hertz_coefficient : zhai_hertz_coefficient(params.wheel_radius);
  const double delta = ContactLaw(ContactModel::Hertz, c_h).compression(std::max(wheel_load, 0.0));
  return 2.0 * std::sqrt(params.wheel_radius * delta);
}

}  // namespace dati::model
