#include "model/rail_irregularities.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <utility>

namespace dati::model {

namespace detail {

std::string format_double(double value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

void throw_bad_value(const std::string& name, const char* key, double value, const std::string& allowed) {
  throw InputError(name + "." + key, format_double(value), allowed);
}

void throw_bad_word(const std::string& name, const char* key, const std::string& value,
                    const std::vector<std::string>& allowed) {
  std::string words;
  for (const std::string& word : allowed) words += (words.empty() ? "" : " | ") + word;
  throw InputError(name + "." + key, value, "unknown word; allowed: " + words);
}

}  // namespace detail

namespace {

using detail::throw_bad_value;
constexpr double kPi = std::numbers::pi;

void require_finite(const std::string& name, const char* key, double value, const char* unit) {
  if (!std::isfinite(value)) throw_bad_value(name, key, value, std::string("must be finite (") + unit + ")");
}

void require_positive(const std::string& name, const char* key, double value, const char* unit) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw_bad_value(name, key, value, std::string("must be > 0 and finite (") + unit + ")");
  }
}

/// The cosine bump 1/2 (1 - cos 2 pi s) on 0 < s < 1 and its derivative d/ds; 0 outside.
double cosine_bump(double s) {
  return (s > 0.0 && s < 1.0) ? 0.5 * (1.0 - std::cos(2.0 * kPi * s)) : 0.0;
}
double cosine_bump_slope(double s) {
  return (s > 0.0 && s < 1.0) ? kPi * std::sin(2.0 * kPi * s) : 0.0;
}

/// The V (triangle) 1 - |2 s - 1| on 0 < s < 1 (peak 1 at s = 1/2) and d/ds; 0 outside.
double triangle(double s) {
  return (s > 0.0 && s < 1.0) ? 1.0 - std::abs(2.0 * s - 1.0) : 0.0;
}
double triangle_slope(double s) {
  if (!(s > 0.0 && s < 1.0)) return 0.0;
  return s < 0.5 ? 2.0 : -2.0;  // at the apex s = 1/2: the rising arm's slope
}

}  // namespace

std::vector<std::string> ramp_shape_names() {
  return {"linear", "cosine"};
}

RampShape parse_ramp_shape(const std::string& word, const std::string& name) {
  if (word == "linear") return RampShape::Linear;
  if (word == "cosine") return RampShape::Cosine;
  detail::throw_bad_word(name, "shape", word, ramp_shape_names());
}

// ---------------------------------------------------------------------------------------------------
DippedJointIrregularity::DippedJointIrregularity(double start, double length, double total_angle,
                                                 RampShape shape, const std::string& name)
    : start_(start), length_(length), depth_(0.0), shape_(shape) {
  require_finite(name, "start", start, "m");
  require_positive(name, "length", length, "m");
  if (!(total_angle > 0.0 && total_angle < kPi)) {
    throw_bad_value(name, "angle", total_angle, "the total dip angle 2 alpha must be in (0, pi) (rad)");
  }
  const double arm_slope = std::tan(0.5 * total_angle);
  depth_ = shape == RampShape::Linear ? 0.5 * length * arm_slope : length * arm_slope / kPi;
}

double DippedJointIrregularity::elevation(double x) const {
  const double s = (x - start_) / length_;
  return depth_ * (shape_ == RampShape::Linear ? triangle(s) : cosine_bump(s));
}

std::optional<double> DippedJointIrregularity::slope(double x) const {
  const double s = (x - start_) / length_;
  return depth_ / length_ * (shape_ == RampShape::Linear ? triangle_slope(s) : cosine_bump_slope(s));
}

// ---------------------------------------------------------------------------------------------------
BadWeldIrregularity::BadWeldIrregularity(double start, double length, double depth, const std::string& name)
    : start_(start), length_(length), depth_(depth) {
  require_finite(name, "start", start, "m");
  require_positive(name, "length", length, "m");
  require_finite(name, "depth", depth, "m; > 0 a dip, < 0 a bump");
}

double BadWeldIrregularity::elevation(double x) const {
  return depth_ * cosine_bump((x - start_) / length_);
}

std::optional<double> BadWeldIrregularity::slope(double x) const {
  return depth_ / length_ * cosine_bump_slope((x - start_) / length_);
}

// ---------------------------------------------------------------------------------------------------
RailJointStepIrregularity::RailJointStepIrregularity(double start, double length, double height,
                                                     RampShape shape, const std::string& name)
    : start_(start), length_(length), height_(height), shape_(shape) {
  require_finite(name, "start", start, "m");
  require_positive(name, "length", length, "m, the ramp length");
  require_finite(name, "depth", height, "m, the step height; > 0 steps down");
}

double RailJointStepIrregularity::support_end() const {
  return std::numeric_limits<double>::infinity();
}

double RailJointStepIrregularity::elevation(double x) const {
  const double s = (x - start_) / length_;
  if (s <= 0.0) return 0.0;
  if (s >= 1.0) return height_;
  return height_ * (shape_ == RampShape::Linear ? s : 0.5 * (1.0 - std::cos(kPi * s)));
}

std::optional<double> RailJointStepIrregularity::slope(double x) const {
  const double s = (x - start_) / length_;
  if (!(s > 0.0 && s < 1.0)) return 0.0;
  return height_ / length_ * (shape_ == RampShape::Linear ? 1.0 : 0.5 * kPi * std::sin(kPi * s));
}

// ---------------------------------------------------------------------------------------------------
CorrugationIrregularity::CorrugationIrregularity(double start, std::optional<double> end, double wavelength,
                                                 double amplitude, std::optional<double> taper,
                                                 const std::string& name)
    : start_(start), end_(0.0), wavelength_(wavelength), amplitude_(amplitude), taper_(0.0) {
  require_finite(name, "start", start, "m");
  if (!end)
    throw InputError(name + ".end", "", "not given; corrugation needs the x where it ends (m, > start)",
                     name + ".end: not given; corrugation needs the x where it ends (m, > start)");
  end_ = *end;
  if (!std::isfinite(end_) || !(end_ > start)) {
    throw_bad_value(name, "end", end_,
                    "must be finite and > start = " + detail::format_double(start) + " (m)");
  }
  require_positive(name, "wavelength", wavelength, "m");
  require_finite(name, "amplitude", amplitude, "m");
  const double half = 0.5 * (end_ - start_);
  taper_ = taper ? *taper : std::min(wavelength, half);
  if (!(taper_ > 0.0 && taper_ <= half)) {
    throw_bad_value(name, "taper", taper_,
                    "must be > 0 and <= (end - start)/2 = " + detail::format_double(half) + " (m)");
  }
}

double CorrugationIrregularity::elevation(double x) const {
  if (!(x > start_ && x < end_)) return 0.0;
  const double d = std::min(x - start_, end_ - x);  // distance to the nearer end
  const double w = d < taper_ ? 0.5 * (1.0 - std::cos(kPi * d / taper_)) : 1.0;
  return w * amplitude_ * std::sin(2.0 * kPi * (x - start_) / wavelength_);
}

std::optional<double> CorrugationIrregularity::slope(double x) const {
  if (!(x > start_ && x < end_)) return 0.0;
  const double phase = 2.0 * kPi * (x - start_) / wavelength_;
  const double g = amplitude_ * std::sin(phase);
  const double dg = amplitude_ * 2.0 * kPi / wavelength_ * std::cos(phase);
  const bool near_start = x - start_ <= end_ - x;
  const double d = near_start ? x - start_ : end_ - x;
  if (d >= taper_) return dg;
  const double w = 0.5 * (1.0 - std::cos(kPi * d / taper_));
  const double dw_dd = 0.5 * kPi / taper_ * std::sin(kPi * d / taper_);
  const double dw = near_start ? dw_dd : -dw_dd;  // d = x - start or end - x
  return dw * g + w * dg;
}

// ---------------------------------------------------------------------------------------------------
TabulatedIrregularity::TabulatedIrregularity(std::vector<double> x, std::vector<double> r,
                                             const std::string& key, const std::string& value)
    : x_(std::move(x)), r_(std::move(r)) {
  // Messages "<key> = <value>: <detail>" (or "measured: <detail>" without a key), naming the key
  // that gave the table (irregularity.N.file for a measured profile).
  const std::string name = key.empty() ? std::string("measured") : key + " = " + value;
  const auto refuse = [&](const std::string& detail) {
    throw InputError(key, value, detail, name + ": " + detail);
  };
  if (x_.size() != r_.size()) {
    refuse(std::to_string(x_.size()) + " x values but " + std::to_string(r_.size()) +
           " r values; a tabulated profile needs one r per x");
  }
  if (x_.size() < 2) {
    refuse(std::to_string(x_.size()) + " point(s); a tabulated profile needs at least 2 points (x, r)");
  }
  for (std::size_t i = 0; i < x_.size(); ++i) {
    const std::string point = "point " + std::to_string(i) + " (from 0): ";
    if (!std::isfinite(x_[i])) refuse(point + "x = " + detail::format_double(x_[i]) + " is not finite");
    if (!std::isfinite(r_[i])) refuse(point + "r = " + detail::format_double(r_[i]) + " is not finite");
    if (i > 0 && !(x_[i] > x_[i - 1])) {
      refuse(point + "x = " + detail::format_double(x_[i]) + " is not greater than x = " +
             detail::format_double(x_[i - 1]) + " of point " + std::to_string(i - 1) + " (" +
             (x_[i] == x_[i - 1] ? "duplicate" : "unsorted") + "; x must increase strictly)");
    }
  }
}

std::size_t TabulatedIrregularity::segment(double x) const {
  // First point with x_j > x; the segment starts one before it. x_.back() itself maps to the last segment.
  const auto upper = std::upper_bound(x_.begin(), x_.end(), x);
  const auto j = static_cast<std::size_t>(upper - x_.begin());
  return std::min(j, x_.size() - 1) - 1;
}

double TabulatedIrregularity::elevation(double x) const {
  if (!(x >= x_.front() && x <= x_.back())) return 0.0;
  const std::size_t i = segment(x);
  const double t = (x - x_[i]) / (x_[i + 1] - x_[i]);
  return r_[i] + t * (r_[i + 1] - r_[i]);
}

std::optional<double> TabulatedIrregularity::slope(double x) const {
  if (!(x >= x_.front() && x <= x_.back())) return 0.0;
  const std::size_t i = segment(x);
  return (r_[i + 1] - r_[i]) / (x_[i + 1] - x_[i]);
}

}  // namespace dati::model
