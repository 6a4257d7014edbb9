#include "model/wheel_defects.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "model/rail_irregularities.hpp"

namespace dati::model {

namespace {

using detail::format_double;
using detail::throw_bad_value;
constexpr double kPi = std::numbers::pi;

void check_radius(const std::string& name, double radius) {
  if (!(radius > 0.0) || !std::isfinite(radius))
    throw_bad_value(name, "wheel_radius", radius, "must be > 0 and finite (m)");
}

void check_flat_length(const std::string& name, double radius, double length) {
  if (!(length > 0.0 && length < 2.0 * radius)) {
    throw_bad_value(
        name, "length", length,
        "a flat's chord must be > 0 and < the wheel diameter 2 R = " + format_double(2.0 * radius) + " (m)");
  }
}

}  // namespace

std::vector<std::string> wheel_flat_shape_names() {
  return {"new", "rounded"};
}
std::vector<std::string> wheel_defect_types() {
  return {"flat", "out-of-round"};
}

double wheel_flat_depth(double wheel_radius, double length) {
  check_radius("wheel_flat_depth", wheel_radius);
  check_flat_length("wheel_flat_depth", wheel_radius, length);
  const double quarter_square = 0.25 * length * length;
  return quarter_square / (wheel_radius + std::sqrt(wheel_radius * wheel_radius - quarter_square));
}

// ---------------------------------------------------------------------------------------------------
WheelDefect WheelDefect::flat(WheelFlatShape shape, double wheel_radius, double length,
                              std::optional<double> depth, const std::string& name) {
  check_radius(name, wheel_radius);
  check_flat_length(name, wheel_radius, length);
  WheelDefect defect;
  defect.radius_ = wheel_radius;
  defect.length_ = length;
  const double chord_depth = wheel_flat_depth(wheel_radius, length);
  if (shape == WheelFlatShape::New) {
    if (depth) {
      throw_bad_value(name, "depth", *depth,
                      "a new flat's depth follows from length and wheel_radius (R - sqrt(R^2 - L^2/4) = " +
                          format_double(chord_depth) + " m); give depth only for shape = rounded");
    }
    defect.kind_ = Kind::NewFlat;
    defect.depth_ = chord_depth;
    defect.half_angle_ = std::asin(0.5 * length / wheel_radius);
  } else {
    defect.kind_ = Kind::RoundedFlat;
    defect.depth_ = depth ? *depth : chord_depth;
    if (!(defect.depth_ > 0.0 && defect.depth_ < wheel_radius)) {
      throw_bad_value(name, "depth", defect.depth_,
                      "must be > 0 and < wheel_radius = " + format_double(wheel_radius) + " (m)");
    }
  }
  return defect;
}

WheelDefect WheelDefect::out_of_round(double wheel_radius, int order, double amplitude, double phase,
                                      const std::string& name) {
  check_radius(name, wheel_radius);
  if (order < 1) throw_bad_value(name, "order", order, "must be an integer >= 1 (waves per revolution)");
  if (!(amplitude >= 0.0 && amplitude < wheel_radius)) {
    throw_bad_value(name, "amplitude", amplitude,
                    "must be >= 0 and < wheel_radius = " + format_double(wheel_radius) + " (m)");
  }
  if (!std::isfinite(phase)) throw_bad_value(name, "phase", phase, "must be finite (rad)");
  WheelDefect defect;
  defect.kind_ = Kind::OutOfRound;
  defect.radius_ = wheel_radius;
  defect.depth_ = amplitude;
  defect.order_ = order;
  defect.phase_ = phase;
  return defect;
}

double WheelDefect::circumference() const {
  return 2.0 * kPi * radius_;
}

double WheelDefect::extent() const {
  switch (kind_) {
    case Kind::NewFlat:
      return 2.0 * radius_ * half_angle_;
    case Kind::RoundedFlat:
      return length_;
    case Kind::OutOfRound:
      break;
  }
  return circumference();
}

double WheelDefect::reduce(double rolled_distance) const {
  const double c = circumference();
  const double u = rolled_distance - c * std::floor(rolled_distance / c);
  return u < c ? u : 0.0;  // u == c only by rounding of a tiny negative s: the same point as 0
}

double WheelDefect::elevation(double rolled_distance) const {
  if (kind_ == Kind::OutOfRound) return depth_ * std::cos(order_ * rolled_distance / radius_ + phase_);
  const double u = reduce(rolled_distance);
  if (kind_ == Kind::RoundedFlat) {
    if (!(u < length_)) return 0.0;
    return 0.5 * depth_ * (1.0 - std::cos(2.0 * kPi * u / length_));
  }
  const double theta = u / radius_ - half_angle_;
  if (!(theta < half_angle_)) return 0.0;
  // R - R cos(theta0) / cos(theta) = R (cos theta - cos theta0) / cos theta, the difference of cosines
  // as 2 sin((theta0 + theta)/2) sin((theta0 - theta)/2) (no cancellation near the edges).
  const double difference =
      2.0 * std::sin(0.5 * (half_angle_ + theta)) * std::sin(0.5 * (half_angle_ - theta));
  return radius_ * difference / std::cos(theta);
}

double WheelDefect::slope(double rolled_distance) const {
  if (kind_ == Kind::OutOfRound) {
    return -depth_ * order_ / radius_ * std::sin(order_ * rolled_distance / radius_ + phase_);
  }
  const double u = reduce(rolled_distance);
  if (kind_ == Kind::RoundedFlat) {
    if (!(u < length_)) return 0.0;
    return depth_ * kPi / length_ * std::sin(2.0 * kPi * u / length_);
  }
  const double theta = u / radius_ - half_angle_;
  if (!(theta < half_angle_)) return 0.0;
  const double cos_theta = std::cos(theta);
  return -std::cos(half_angle_) * std::sin(theta) / (cos_theta * cos_theta);
}

// ---------------------------------------------------------------------------------------------------
WheelDefect make_wheel_defect(const WheelDefectParams& params, double default_wheel_radius) {
  const double radius = params.wheel_radius.value_or(default_wheel_radius);
  if (params.type == "flat") {
    WheelFlatShape shape = WheelFlatShape::New;
    if (params.shape == "rounded") {
      shape = WheelFlatShape::Rounded;
    } else if (params.shape != "new") {
      detail::throw_bad_word(params.name, "shape", params.shape, wheel_flat_shape_names());
    }
    return WheelDefect::flat(shape, radius, params.length, params.depth, params.name);
  }
  if (params.type == "out-of-round") {
    return WheelDefect::out_of_round(radius, params.order, params.amplitude, params.phase, params.name);
  }
  detail::throw_bad_word(params.name, "type", params.type, wheel_defect_types());
}

void WheelDefectProfile::add(std::size_t wheel, double position, const WheelDefect& defect) {
  if (wheel >= per_wheel_.size()) {
    throw std::out_of_range("WheelDefectProfile::add: wheel index " + std::to_string(wheel) +
                            " >= wheel count " + std::to_string(per_wheel_.size()));
  }
  per_wheel_[wheel].push_back({position, defect});
}

bool WheelDefectProfile::empty() const {
  return std::all_of(per_wheel_.begin(), per_wheel_.end(), [](const auto& list) { return list.empty(); });
}

double WheelDefectProfile::elevation(std::size_t wheel, double x) const {
  assert(wheel < per_wheel_.size());
  double r = 0.0;
  for (const Placement& placement : per_wheel_[wheel])
    r += placement.defect.elevation(x - placement.position);
  return r;
}

double WheelDefectProfile::slope(std::size_t wheel, double x) const {
  assert(wheel < per_wheel_.size());
  double s = 0.0;
  for (const Placement& placement : per_wheel_[wheel]) s += placement.defect.slope(x - placement.position);
  return s;
}

WheelDefectProfile make_wheel_defect_profile(const std::vector<WheelDefectParams>& sections,
                                             std::size_t wheel_count, double default_wheel_radius) {
  WheelDefectProfile profile(wheel_count);
  for (const WheelDefectParams& params : sections) {
    const WheelDefect defect = make_wheel_defect(params, default_wheel_radius);
    if (!std::isfinite(params.position))
      throw_bad_value(params.name, "position", params.position, "must be finite (m)");
    std::vector<bool> chosen(wheel_count, false);
    std::string listed;  // the list as an INI value, for messages: "1, 9"
    for (const int number : params.wheels) listed += (listed.empty() ? "" : ", ") + std::to_string(number);
    for (const int number : params.wheels) {
      if (number < 1 || static_cast<std::size_t>(number) > wheel_count) {
        throw InputError(params.name + ".wheels", listed,
                         "wheel " + std::to_string(number) + " does not exist; the train has wheels 1 .. " +
                             std::to_string(wheel_count) + " (from the leading wheel)");
      }
      if (chosen[static_cast<std::size_t>(number - 1)]) {
        throw InputError(
            params.name + ".wheels", listed,
            "wheel " + std::to_string(number) + " is listed twice; expected each wheel number once");
      }
      chosen[static_cast<std::size_t>(number - 1)] = true;
    }
    if (params.wheels.empty()) chosen.assign(wheel_count, true);
    for (std::size_t wheel = 0; wheel < wheel_count; ++wheel) {
      if (chosen[wheel]) profile.add(wheel, params.position, defect);
    }
  }
  return profile;
}

}  // namespace dati::model
