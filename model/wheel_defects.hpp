#pragma once
// Wheel-surface defects (docs/irregularities.md): wheel flats, new (chord) or rounded (haversine), and wheel
// out-of-roundness as one harmonic of order n, each a function of the wheel's ROLLED DISTANCE s (m).
//
// Sign: r_w(s) > 0 LOWERS the wheel's running surface toward the wheel centre (material missing, as
// on a flat), i.e. it acts exactly like a rail dip r > 0: the contact compression of wheel j at x_j is
//   delta_j = z_wheel,j - z_rail(x_j) - r_rail(x_j) - r_w,j(s_j)          (z positive downward),
// and f = C_H delta^1.5 for delta > 0. Rolling without slip, the wheel turns by s / R, so a defect
// repeats every revolution, s -> s + 2 pi R.
//
// Rolled distance: s = x_j - position, where x_j is the wheel's contact x and `position` (m) is the x
// at which the defect's origin (a flat's leading edge, the harmonic's phase reference) is under the
// wheel; the defect is then under the wheel at every x = position + n 2 pi R, n any integer. (This is
// "x travelled since t = 0 plus a phase" with phase = x_j(0) - position.)
//
// Errors: std::invalid_argument "<name>.<key> = <value>: <what is allowed>", <name> the section.
// Docs: docs/irregularities.md.

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "model/parameters.hpp"

namespace dati::model {

enum class WheelFlatShape { New, Rounded };
/// "new", "rounded".
std::vector<std::string> wheel_flat_shape_names();
/// "flat", "out-of-round".
std::vector<std::string> wheel_defect_types();

/// Depth of a new flat, the sagitta of a chord of length L on radius R: d = R - sqrt(R^2 - L^2/4)
/// (~ L^2 / 8R), evaluated as (L^2/4) / (R + sqrt(R^2 - L^2/4)) to avoid cancellation. m.
/// Requires R > 0 and 0 < L < 2R (std::invalid_argument otherwise).
double wheel_flat_depth(double wheel_radius, double length);

class WheelDefect {
 public:
  enum class Kind { NewFlat, RoundedFlat, OutOfRound };

  /// A wheel flat of chord length `length` on a wheel of radius `wheel_radius`; the flat's leading edge
  /// is at s = 0 (mod 2 pi R).
  ///  New: the chord itself. With theta0 = asin(L / 2R) and theta = s / R - theta0 over the flat's arc
  ///       0 <= s <= 2 R theta0, the rim is cut back radially to the chord:
  ///         r_w = R - R cos(theta0) / cos(theta)     (max d = R - sqrt(R^2 - L^2/4) at the middle).
  ///       Slope dr_w/ds = -cos(theta0) sin(theta) / cos^2(theta): +-tan(theta0) at the edges (corners).
  ///  Rounded: the haversine  r_w = (d/2)(1 - cos(2 pi s / L)) over 0 <= s <= L (slope continuous),
  ///       d = `depth` when given (0 < d < R), else the new flat's depth for the same L.
  /// Requires finite R > 0, 0 < length < 2R; `depth` only for Rounded.
  static WheelDefect flat(WheelFlatShape shape, double wheel_radius, double length,
                          std::optional<double> depth = std::nullopt,
                          const std::string& name = "wheel_defect");
  /// Out-of-roundness as one harmonic: r_w = amplitude cos(order s / R + phase), `order` waves per
  /// revolution. Requires finite R > 0, order >= 1, 0 <= amplitude < R, finite phase.
  static WheelDefect out_of_round(double wheel_radius, int order, double amplitude, double phase,
                                  const std::string& name = "wheel_defect");

  /// r_w(s), m (> 0 lowers the running surface), for any rolled distance s (m); periodic in 2 pi R.
  double elevation(double rolled_distance) const;
  /// dr_w/ds (dimensionless). At a new flat's corners the one-sided value from inside the flat.
  double slope(double rolled_distance) const;

  Kind kind() const { return kind_; }
  double wheel_radius() const { return radius_; }
  double circumference() const;  ///< 2 pi R, m
  /// Flats: the depth d (m). Out-of-roundness: the amplitude (m).
  double depth() const { return depth_; }
  /// Flats: the rolled distance over which the flat is in contact per revolution (the arc 2 R theta0
  /// for New, L for Rounded), m; out-of-roundness: the circumference.
  double extent() const;

 private:
  WheelDefect() = default;
  /// s reduced to [0, 2 pi R).
  double reduce(double rolled_distance) const;

  Kind kind_ = Kind::NewFlat;
  double radius_ = 0.0;
  double length_ = 0.0;      ///< chord length L (flats)
  double depth_ = 0.0;       ///< d (flats) or amplitude (out-of-round)
  double half_angle_ = 0.0;  ///< theta0 (new flats)
  int order_ = 0;
  double phase_ = 0.0;
};

/// One defect from its section; `default_wheel_radius` (m) stands in for an empty wheel_radius.
/// Throws std::invalid_argument naming <name>.<key> (type, shape, length, depth, wheel_radius, order,
/// amplitude, phase) with the value.
WheelDefect make_wheel_defect(const WheelDefectParams& params, double default_wheel_radius);

/// The run's wheel defects: for each wheel of the train (index from 0 in train order, as
/// model::train_wheels), the defects it carries, each with its position. Built once; elevation() does
/// no allocation (a short loop over that wheel's defects).
class WheelDefectProfile {
 public:
  WheelDefectProfile() = default;  ///< no wheels, no defects
  explicit WheelDefectProfile(std::size_t wheel_count) : per_wheel_(wheel_count) {}

  /// Puts `defect` on wheel `wheel` (from 0) with its origin at `position` (m). Throws
  /// std::out_of_range for a wheel index >= wheel_count().
  void add(std::size_t wheel, double position, const WheelDefect& defect);

  std::size_t wheel_count() const { return per_wheel_.size(); }
  bool empty() const;
  std::size_t defect_count(std::size_t wheel) const { return per_wheel_[wheel].size(); }

  /// sum of r_w(x - position) of wheel `wheel`'s defects, m; x is the wheel's contact x (m).
  /// 0 for a wheel without defects. Precondition: wheel < wheel_count().
  double elevation(std::size_t wheel, double x) const;
  /// The sum of their slopes dr_w/ds (= dr_w/dx, since ds = dx).
  double slope(std::size_t wheel, double x) const;

 private:
  struct Placement {
    double position;
    WheelDefect defect;
  };
  std::vector<std::vector<Placement>> per_wheel_;
};

/// The profile of every [wheel_defect.N] section on a train of `wheel_count` wheels. A section's
/// `wheels` (numbers from 1) must lie in 1 .. wheel_count without repeats (std::invalid_argument naming
/// <name>.wheels and the number otherwise); empty = every wheel.
WheelDefectProfile make_wheel_defect_profile(const std::vector<WheelDefectParams>& sections,
                                             std::size_t wheel_count, double default_wheel_radius);

}  // namespace dati::model
