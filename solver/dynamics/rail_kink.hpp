#pragma once
// The massless rail kink under each wheel (docs/dynamics.md section 5).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include "model/rounding.hpp"
#include "model/track.hpp"
#include "solver/linear_solver.hpp"

namespace dati::solver {

/// The massless rail kink of a wheel (docs/dynamics.md, section 5). A load on a shear-flexible rail
/// kinks the deflection line under it (slope jump f / kappa G A, spread over the contact patch); as
/// the load crosses a rail node the node's material velocity changes by -v f / kappa G A within the
/// patch's passage, which the continuum does with a negligible force (the rail under the patch weighs
/// grams) but a node of mass ~ rho A L could only do with an impulse rho A L v f / kappa G A from the
/// contact (0.29 N s per crossing for the ICE2: a force dip at every node). So the nodes' share of
/// the kink is carried without inertia, like the loaded element's interior:
///   u = u_massive + f sum_n phi_h(x - x_n) e_w(n),
///   phi(d) = L (1 - |d|/L)^2 / (4 kappa G A) for |d| < L (0 beyond),
///   phi_h(d) = (1 / 2h) int_{-h}^{h} phi(d + s) ds    (the patch's mean; phi_h = phi for h = 0),
/// phi continuous with continuous slope except at d = 0, where its slope jumps by exactly the
/// point load's static kink -1 / kappa G A; phi_h is smooth. Only u_massive carries inertia and
/// damping; zero for an Euler-Bernoulli rail.
class KinkShape {
 public:
  /// Equal elements of length element_length on both sides of the node.
  KinkShape(double element_length, double shear_compliance, double half)
      : left_(element_length),
        right_(element_length),
        shear_(shear_compliance),
        half_(half),
        amplitude_(0.25 * element_length * shear_compliance),
        slope_left_(0.5 * shear_compliance),
        slope_right_(0.5 * shear_compliance),
        area_left_(element_length * element_length * shear_compliance / 12.0),
        area_right_(area_left_) {}
  /// A node between elements of lengths left and right (a track whose sleeper spacing varies):
  /// phi(d) = A (1 - |d|/L_d)^2, L_d the element on d's side, A = s L_l L_r / (2 (L_l + L_r)) so that
  /// the slope still jumps by exactly -s = -1 / kappa G A at d = 0 (A = s L / 4 for equal elements).
  KinkShape(double left, double right, double shear_compliance, double half)
      : left_(left),
        right_(right),
        shear_(shear_compliance),
        half_(half),
        amplitude_(shear_compliance * left * right / (2.0 * (left + right))),
        slope_left_(2.0 * amplitude_ / left),
        slope_right_(2.0 * amplitude_ / right),
        area_left_(amplitude_ * left / 3.0),
        area_right_(amplitude_ * right / 3.0) {}
  double reach() const { return std::max(left_, right_) + half_; }  ///< phi_h = 0 for |d| >= reach
  double shear_compliance() const { return shear_; }
  double half() const { return half_; }
  /// phi_h(d), m/N.
  double value(double d) const {
    if (half_ == 0.0) return phi(d);
    return (antiderivative(d + half_) - antiderivative(d - half_)) / (2.0 * half_);
  }
  /// d phi_h / dd, 1/N (0 at the kink of a point load).
  double slope(double d) const {
    if (half_ == 0.0) return d == 0.0 ? 0.0 : dphi(d);
    return (phi(d + half_) - phi(d - half_)) / (2.0 * half_);
  }

 private:
  double phi(double d) const {
    const double s = 1.0 - std::abs(d) / (d > 0.0 ? right_ : left_);
    return s > 0.0 ? amplitude_ * s * s : 0.0;
  }
  double dphi(double d) const {
    const double s = 1.0 - std::abs(d) / (d > 0.0 ? right_ : left_);
    return s > 0.0 ? (d > 0.0 ? -slope_right_ : slope_left_) * s : 0.0;
  }
  double antiderivative(double d) const {  // int_0^d phi
    const double length = d > 0.0 ? right_ : left_;
    const double s = std::max(0.0, 1.0 - std::abs(d) / length);
    const double magnitude = (d > 0.0 ? area_right_ : area_left_) * (1.0 - s * s * s);
    return d < 0.0 ? -magnitude : magnitude;
  }
  double left_, right_, shear_, half_;
  double amplitude_;                 ///< phi(0), m/N
  double slope_left_, slope_right_;  ///< |phi'(0-)|, |phi'(0+)|, 1/N
  double area_left_, area_right_;    ///< int phi over each side, m^2/N
};

struct RailKink {
  static constexpr int kMaxNodes = 4;
  int nodes = 0;
  std::array<DofIndex, kMaxNodes> dofs{};      ///< w of the nodes with phi_h != 0
  std::array<std::int64_t, kMaxNodes> node{};  ///< those rail nodes
  std::array<double, kMaxNodes> shape{};       ///< phi_h(x - x_n), m/N
  std::array<double, kMaxNodes> slope{};       ///< d phi_h / dx, 1/N
};

/// shape: the uniformly spaced track's (element_length); a track whose spacing varies takes each
/// node's from its two elements' lengths (the same shear compliance and patch).
inline RailKink rail_kink(const model::Track& track, const KinkShape& shape, double x) {
  RailKink kink;
  const std::int64_t last_node = track.dofs().rail_nodes() - 1;
  std::int64_t first = 0, last = 0;
  if (!track.spaced()) {
    const double le = track.element_length(0);
    first = std::max<std::int64_t>(0, model::ceil_index((x - shape.reach()) / le));
    last = std::min(last_node, model::floor_index((x + shape.reach()) / le));
  } else {
    const double reach = track.longest_element_length() + shape.half();
    first = track.rail_element_at(std::max(0.0, x - reach));
    last = std::min(last_node, track.rail_element_at(std::min(track.length(), x + reach)) + 1);
  }
  for (std::int64_t node = first; node <= last && kink.nodes < RailKink::kMaxNodes; ++node) {
    const double d = x - track.rail_node_x(node);
    double value = 0.0, slope = 0.0;
    if (!track.spaced()) {
      value = shape.value(d);
      slope = shape.slope(d);
    } else {
      const double left = node > 0 ? track.element_length(node - 1) : track.element_length(node);
      const double right = node < last_node ? track.element_length(node) : left;
      const KinkShape local(left, right, shape.shear_compliance(), shape.half());
      value = local.value(d);
      slope = local.slope(d);
    }
    if (value == 0.0) continue;
    const auto k = static_cast<std::size_t>(kink.nodes++);
    kink.dofs[k] = track.dofs().rail_deflection(node);
    kink.node[k] = node;
    kink.shape[k] = value;
    kink.slope[k] = slope;
  }
  return kink;
}

/// The kink part of the track state as last added to the state vectors: per wheel and node, the
/// DOF, displacement (m) and velocity (m/s).
struct KinkState {
  int nodes = 0;
  std::array<DofIndex, RailKink::kMaxNodes> dofs{};
  std::array<double, RailKink::kMaxNodes> displacement{}, velocity{};
};

}  // namespace dati::solver
