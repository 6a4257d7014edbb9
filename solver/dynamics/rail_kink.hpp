#pragma once
// The massless rail kink under each wheel (docs/dynamics.md section 5).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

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
  KinkShape(double element_length, double shear_compliance, double half)
      : length_(element_length), shear_(shear_compliance), half_(half) {}
  double reach() const { return length_ + half_; }  ///< phi_h = 0 for |d| >= reach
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
    const double s = 1.0 - std::abs(d) / length_;
    return s > 0.0 ? 0.25 * length_ * shear_ * s * s : 0.0;
  }
  double dphi(double d) const {
    const double s = 1.0 - std::abs(d) / length_;
    return s > 0.0 ? (d > 0.0 ? -0.5 : 0.5) * shear_ * s : 0.0;
  }
  double antiderivative(double d) const {  // int_0^d phi
    const double s = std::max(0.0, 1.0 - std::abs(d) / length_);
    const double magnitude = length_ * length_ * shear_ / 12.0 * (1.0 - s * s * s);
    return d < 0.0 ? -magnitude : magnitude;
  }
  double length_, shear_, half_;
};

struct RailKink {
  static constexpr int kMaxNodes = 4;
  int nodes = 0;
  std::array<DofIndex, kMaxNodes> dofs{};      ///< w of the nodes with phi_h != 0
  std::array<std::int64_t, kMaxNodes> node{};  ///< those rail nodes
  std::array<double, kMaxNodes> shape{};       ///< phi_h(x - x_n), m/N
  std::array<double, kMaxNodes> slope{};       ///< d phi_h / dx, 1/N
};

inline RailKink rail_kink(const model::Track& track, const KinkShape& shape, double x) {
  RailKink kink;
  const double le = track.element_length();
  const std::int64_t last_node = track.dofs().rail_nodes() - 1;
  const auto first =
      std::max<std::int64_t>(0, static_cast<std::int64_t>(std::ceil((x - shape.reach()) / le)));
  const auto last = std::min(last_node, static_cast<std::int64_t>(std::floor((x + shape.reach()) / le)));
  for (std::int64_t node = first; node <= last && kink.nodes < RailKink::kMaxNodes; ++node) {
    const double d = x - track.rail_node_x(node);
    const double value = shape.value(d);
    if (value == 0.0) continue;
    const auto k = static_cast<std::size_t>(kink.nodes++);
    kink.dofs[k] = track.dofs().rail_deflection(node);
    kink.node[k] = node;
    kink.shape[k] = value;
    kink.slope[k] = shape.slope(d);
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
