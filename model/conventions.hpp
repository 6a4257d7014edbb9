#pragma once
// Conventions used throughout dati, stated once.
//
// Units: SI everywhere — metres, kilograms, seconds, newtons, pascals, radians. Names carry no unit
//        suffix inside the library; the few quantities printed in other units (mm, cm/s, g, kN in
//        the maxima table) are converted in io/ only, at the point of printing.
// Axes:  x runs along the track, x = 0 at the first sleeper (sleeper i at x = i * sleeper_spacing);
//        trains run towards +x. z (every vertical displacement w, z_s, z_b, z_c, ...) is positive
//        DOWNWARD; a downward force is positive. Rail rotation theta is the cross-section rotation,
//        positive when w grows with x (theta = dw/dx for an Euler-Bernoulli rail).
// Pitch: vehicle pitch angles are positive nose-down (the leading end moves down, +z).
// Irregularity: r(x) > 0 lowers the rail surface (a dip); the contact compression is
//        delta = z_wheel - z_rail(x) - r(x) and the Hertz force is f = C_H * delta^1.5 for delta > 0.
// Track values (mass, stiffness, damping of pads, sleepers, ballast, formation) are PER RAIL SEAT;
// vehicle values are for the WHOLE vehicle and are halved by model/ for the single-rail model.

#include <cstdint>

namespace dati {

/// Index of a degree of freedom of the track's global system (0-based, numbered along the track).
using DofIndex = std::int64_t;

/// Standard gravity, m/s^2.
inline constexpr double kGravity = 9.81;

}  // namespace dati
