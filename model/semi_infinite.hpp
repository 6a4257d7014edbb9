#pragma once
// The boundary elements at the two ends of the finite track.
//
// Semi-infinite end: the rail continuing beyond the end node to infinity, replaced by an
// Euler-Bernoulli beam on the equivalent continuous visco-elastic foundation. Its exact static end
// stiffness on (w, theta = dw/dx) of the end node, with beta = (k / 4 EI)^(1/4), is
//   K_end = EI [[4 beta^3, s 2 beta^2], [s 2 beta^2, 2 beta]],   s = +1 (continues to +inf),
//                                                                s = -1 (continues to -inf);
// (derivation: the decaying solution w = e^(-beta x)(A cos beta x + B sin beta x), x >= 0, with
// w(0) = w0, w'(0) = theta0, gives the end force EI w'''(0) = EI (4 beta^3 w0 + 2 beta^2 theta0) and
// the end moment -EI w''(0) = EI (2 beta^2 w0 + 2 beta theta0); mirroring x -> -x flips theta).
// Its damping is the dashpot of docs/model.md, "Semi-infinite ends": C_end = K_end / omega_0 with
// the cut-on frequency omega_0 = sqrt(k / m) of the equivalent beam on its foundation. See
// semi_infinite_end() for the reasoning.
//
// Clamped end (comparison runs only): penalty springs on w and theta. Free end: no element.

#include "model/element.hpp"

namespace dati::model {

/// Which end of the track: Left = the rail continues to -inf from rail node 0 (ElementView index 0),
/// Right = it continues to +inf from the last rail node (index 1).
enum class EndSide : int { Left = 0, Right = 1 };

/// The equivalent continuous track beyond an end, SI.
struct EquivalentBeam {
  double bending_stiffness = 0.0;   ///< EI, N m^2, > 0
  double foundation_modulus = 0.0;  ///< k, N/m^2, > 0 (support series stiffness / spacing)
  double mass_per_length = 0.0;     ///< m, kg/m, >= 0 (Track: rail plus sleepers per length)
};

/// beta = (k / 4 EI)^(1/4), 1/m.
double foundation_wavenumber(const EquivalentBeam& beam);

/// Stiffness and dashpot of the semi-infinite end on (w, theta) of the end node; no mass.
/// kind = SemiInfiniteEnd, size = 2. Throws std::invalid_argument for EI <= 0 or k <= 0.
ElementMatrices semi_infinite_end(const EquivalentBeam& beam, EndSide side);

/// Penalty springs holding (w, theta) of an end node: stiffness diag(w_penalty, theta_penalty) in
/// N/m and N m/rad; no damping, no mass. kind = SemiInfiniteEnd (the end slot of the stream), size 2.
ElementMatrices clamped_end(double w_penalty, double theta_penalty);

/// Factor on the rail element's largest diagonal stiffness of each DOF type that makes the clamped
/// end's penalty springs (the relative error of the held DOFs is about 1 / kClampPenaltyFactor).
inline constexpr double kClampPenaltyFactor = 1e8;

}  // namespace dati::model
