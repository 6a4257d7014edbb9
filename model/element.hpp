#pragma once
// Track elements as a solver sees them: a few DOFs and dense symmetric stiffness, damping and mass
// matrices. Identical elements share one *prototype* (the matrices); the element stream hands out
// lightweight views that name the prototype and the global DOFs, so a stream over millions of
// elements allocates nothing and copies no matrices. A support whose values vary along the track
// has an element of its own, built in the stream's frame as it is visited (prototype = -1).

#include <array>
#include <cstdint>

#include "model/conventions.hpp"

namespace dati::model {

/// Largest number of DOFs of one element.
inline constexpr int kMaxElementDofs = 8;

enum class ElementKind : std::uint8_t {
  RailBeam,         ///< Timoshenko or Euler-Bernoulli rail element: (w1, theta1, w2, theta2)
  Support,          ///< pad + sleeper mass + ballast spring + ballast mass + formation: (w_rail, z_s, z_b)
  BallastShear,     ///< shear spring/dashpot between neighbouring ballast masses: (z_b,i, z_b,i+1)
  SemiInfiniteEnd,  ///< the rail continuing to -inf (index 0) or +inf (index 1): (w, theta)
  SleeperBeam,      ///< half-sleeper beam element on visco-elastic foundation (flexible sleeper)
  Other,
};

/// Dense matrices of one element kind, symmetric, column-major size x size (leading dimension =
/// size). Entries past size*size are zero and unused.
struct ElementMatrices {
  ElementKind kind = ElementKind::Other;
  int size = 0;
  std::array<double, kMaxElementDofs * kMaxElementDofs> stiffness{};  ///< N/m, N, N m (per DOF pair)
  std::array<double, kMaxElementDofs * kMaxElementDofs> damping{};    ///< N s/m, ...
  std::array<double, kMaxElementDofs * kMaxElementDofs> mass{};       ///< kg, kg m, kg m^2

  double& K(int i, int j) { return stiffness[static_cast<std::size_t>(i + j * size)]; }
  double& C(int i, int j) { return damping[static_cast<std::size_t>(i + j * size)]; }
  double& M(int i, int j) { return mass[static_cast<std::size_t>(i + j * size)]; }
  double K(int i, int j) const { return stiffness[static_cast<std::size_t>(i + j * size)]; }
  double C(int i, int j) const { return damping[static_cast<std::size_t>(i + j * size)]; }
  double M(int i, int j) const { return mass[static_cast<std::size_t>(i + j * size)]; }
};

/// One element of the stream: which prototype, on which global DOFs (dofs[0..size)).
struct ElementView {
  ElementKind kind = ElementKind::Other;
  std::int64_t index = 0;  ///< rail element number, support (sleeper) number, or end (0 left, 1 right)
  int size = 0;
  /// Index into Track::prototype(); -1 for an element of its own (a support whose values vary
  /// along the track), whose matrices only `matrices` holds.
  std::int32_t prototype = 0;
  const ElementMatrices* matrices = nullptr;  ///< the element's matrices (the prototype's, or its own)
  std::array<DofIndex, kMaxElementDofs> dofs{};
};

}  // namespace dati::model
