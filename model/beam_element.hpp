#pragma once
// The rail's finite element: a two-node Timoshenko beam with the interdependent interpolation of
// Friedman & Kosmatka (Computers & Structures 47, 1993), exact for statics (a beam without load
// between its nodes deflects exactly as the shape functions say), with consistent mass including
// rotary inertia (Rayleigh-Timoshenko). Euler-Bernoulli is the special case shear_flexibility = 0
// (Phi = 0) and rotary_inertia = 0.
//
// DOF order (w1, theta1, w2, theta2); w positive DOWNWARD, theta the cross-section rotation, positive
// when w grows with x (theta = dw/dx for Euler-Bernoulli). The textbook matrices (v up, theta = dv/dx)
// apply unchanged: the beam's energy is even in (w, theta) -> (-w, -theta), so reading the textbook's
// v as our w keeps every entry. Local coordinate xi = (x - x1) / L in [0, 1].

#include <array>

#include "model/element.hpp"
#include "model/parameters.hpp"

namespace dati::model {

/// Cross-section data of a beam, SI.
struct BeamSection {
  double bending_stiffness = 0.0;  ///< EI, N m^2, > 0
  double shear_flexibility = 0.0;  ///< g = EI / (kappa G A), m^2; 0 = no shear deformation (EB)
  double mass_per_length = 0.0;    ///< rho A, kg/m, >= 0
  double rotary_inertia = 0.0;     ///< rho I, kg m (per length); 0 = no rotary inertia (EB)
};

/// The rail's section from [rail]: Timoshenko (g = EI / kappa G A, rho I = m I / A) or
/// Euler-Bernoulli (g = 0, rho I = 0). Throws std::invalid_argument naming a non-positive or
/// non-finite rail.* value that the chosen theory needs.
BeamSection rail_section(const RailParams& rail);

/// Shear parameter Phi = 12 EI / (kappa G A L^2) = 12 g / L^2 of an element of length L (m).
double shear_parameter(const BeamSection& section, double length);

/// Stiffness, mass and Rayleigh damping C = alpha M + beta K of one element of length L (m).
/// alpha in 1/s, beta in s. kind = RailBeam, size = 4.
ElementMatrices beam_element(const BeamSection& section, double length, double rayleigh_alpha = 0.0,
                             double rayleigh_beta = 0.0);

/// Deflection shape functions at xi: w(xi) = sum_k N[k] u_k for u = (w1, theta1, w2, theta2).
/// By reciprocity these are also the consistent nodal loads of a unit point load at xi.
std::array<double, 4> beam_deflection_shape(const BeamSection& section, double length, double xi);

/// Rotation shape functions at xi: theta(xi) = sum_k N[k] u_k (the cross-section rotation psi).
std::array<double, 4> beam_rotation_shape(const BeamSection& section, double length, double xi);

/// Deflection at xi (m per N) of the element with both end nodes held (w and theta fixed) under a
/// unit load at xi: with a = xi L, b = L - a and g = EI / kappa G A,
///   c = a b [a^2 b^2 + 3 g (L^2 + a b) + 36 g^2] / (3 EI L (L^2 + 12 g)),
/// which is the clamped-clamped Euler-Bernoulli Green's function a^3 b^3 / (3 EI L^3) for g = 0 and
/// tends to the shear beam's a b / (kappa G A L) for large g. Exact: the static condensation of the
/// element split at xi into two (exact-for-statics) elements of lengths a and b.
double beam_interior_compliance(const BeamSection& section, double length, double xi);

/// The same for a load of 1 N spread uniformly over [centre - half, centre + half] (local x in m from
/// node 1, 0 <= centre - half, centre + half <= length): the mean deflection over that interval, m/N,
/// of the element with both end nodes held (the double integral of its Green's function over the
/// interval, divided by (2 half)^2). With a = centre, b = L - centre, h = half, g = EI / kappa G A:
///   c = [2ab(a^2 b^2 + 3g(L^2 + ab) + 36g^2) - 2Lg(L^2 + 12g) h - 4ab(ab + 3g) h^2
///        + (2/5) L (L^2 + 12g) h^3 - (2/3)(L^2 - 3ab + 3g) h^4] / (6 EI L (L^2 + 12g)),
/// beam_interior_compliance at h = 0; L^3 / 720 EI for an Euler-Bernoulli element loaded all over.
/// The term linear in h is the shear cusp of the point-load deflection averaged over the patch.
double beam_patch_compliance(const BeamSection& section, double length, double centre, double half);

/// The element's Green's function with both end nodes held: the deflection at local x (m) per newton
/// at local a (0 <= x, a <= length), symmetric in (x, a); beam_interior_compliance(xi) at x = a = xi L.
double beam_interior_green(const BeamSection& section, double length, double x, double a);
/// The deflection at local x per newton spread uniformly over [a1, a2] (0 <= a1 < a2 <= length): the
/// mean of beam_interior_green(x, a) over a, integrated in closed form.
double beam_interior_deflection(const BeamSection& section, double length, double x, double a1, double a2);

}  // namespace dati::model
