#pragma once
// The paper's track: a Rayleigh-Timoshenko rail in finite elements on discrete supports (pad,
// sleeper, ballast mass with shear interlocking, formation), with two semi-infinite boundary
// elements. Built from the parameter structs; offers the DOF map, the element prototypes and the
// element stream in track order, and the interpolation of the rail at any x.

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "model/dof_map.hpp"
#include "model/element.hpp"
#include "model/parameters.hpp"

namespace dati::model {

/// Where a point x on the rail lies and how its deflection follows from the nodal DOFs:
/// w(x) = sum_k weights[k] * u[dofs[k]]. A point load P at x has consistent nodal loads
/// weights[k] * P. interior_compliance (m/N) is the extra deflection at x of the loaded element with
/// its end nodes held (exact by static condensation of the element's interior): the rail deflection
/// under a load P at x is sum_k weights[k] u[dofs[k]] + interior_compliance * P.
struct RailPoint {
  std::int64_t element = 0;  ///< rail element containing x
  double xi = 0.0;           ///< local coordinate in [0, 1]
  std::array<DofIndex, 4> dofs{};
  std::array<double, 4> weights{};
  double interior_compliance = 0.0;
};

/// Rayleigh coefficients C = alpha M + beta K from two modal damping ratios (paper eq. 2-4).
struct RayleighCoefficients {
  double alpha = 0.0;  ///< 1/s
  double beta = 0.0;   ///< s
};
RayleighCoefficients rayleigh_from_ratios(double zeta1, double f1_hz, double zeta2, double f2_hz);

class Track {
 public:
  explicit Track(const Config& config);

  const DofMap& dofs() const { return dofs_; }
  double sleeper_spacing() const { return spacing_; }
  double element_length() const { return spacing_ / dofs_.elements_per_bay(); }
  double sleeper_x(std::int64_t i) const { return static_cast<double>(i) * spacing_; }
  double rail_node_x(std::int64_t node) const { return static_cast<double>(node) * element_length(); }
  double length() const { return sleeper_x(dofs_.sleepers() - 1); }
  std::int64_t middle_sleeper() const { return (dofs_.sleepers() - 1) / 2; }

  /// Series stiffness of one support chain pad-ballast-formation, N/m, and the equivalent continuous
  /// foundation modulus k = K_series / spacing, N/m^2, used by the semi-infinite ends.
  double support_series_stiffness() const;
  double foundation_modulus() const { return support_series_stiffness() / spacing_; }

  const std::vector<ElementMatrices>& prototypes() const { return prototypes_; }
  const ElementMatrices& prototype(std::int32_t id) const { return prototypes_[static_cast<std::size_t>(id)]; }

  /// Every element once, in track order (DOFs first appear and last appear in increasing order).
  void for_each_element(const std::function<void(const ElementView&)>& visit) const;
  std::int64_t element_count() const;

  /// The rail at x, 0 <= x <= length(); throws std::out_of_range outside.
  RailPoint rail_point(double x) const;

  /// Rail-sleeper (pad) force at support i, N, positive when the pad is compressed (rail pushes down):
  /// K_p (w_rail - z_s) + C_p (w_rail' - z_s'). u, v: global displacement and velocity vectors.
  double pad_force(std::int64_t i, const double* u, const double* v) const;
  /// Sleeper-ballast force at support i, N, positive in compression: K_b (z_s - z_b) + C_b (...).
  double ballast_force(std::int64_t i, const double* u, const double* v) const;

 private:
  DofMap dofs_;
  double spacing_;
  Config config_;
  std::vector<ElementMatrices> prototypes_;
  // Prototype ids used by the stream, filled by the constructor.
  std::int32_t rail_prototype_ = -1;
  std::int32_t support_prototype_ = -1;
  std::int32_t shear_prototype_ = -1;  ///< -1 when the ballast has no shear coupling
  std::array<std::int32_t, 2> end_prototypes_{-1, -1};  ///< -1 for free ends
};

}  // namespace dati::model
