#include "model/beam_element.hpp"

#include "model/input_error.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace dati::model {
namespace {

void require_positive(const char* key, double value) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw InputError(key, shown_default(value), "must be a finite value > 0");
  }
}

}  // namespace

BeamSection rail_section(const RailParams& rail) {
  require_positive("rail.youngs_modulus", rail.youngs_modulus);
  require_positive("rail.second_moment", rail.second_moment);
  require_positive("rail.mass_per_length", rail.mass_per_length);
  BeamSection section;
  section.bending_stiffness = rail.youngs_modulus * rail.second_moment;
  section.mass_per_length = rail.mass_per_length;
  if (rail.beam == BeamTheory::Timoshenko) {
    require_positive("rail.shear_modulus", rail.shear_modulus);
    require_positive("rail.area", rail.area);
    require_positive("rail.shear_coefficient", rail.shear_coefficient);
    section.shear_flexibility =
        section.bending_stiffness / (rail.shear_coefficient * rail.shear_modulus * rail.area);
    // rho I = (m / A) I: the density follows from the mass per length and the area.
    section.rotary_inertia = rail.mass_per_length * rail.second_moment / rail.area;
  }
  return section;
}

double shear_parameter(const BeamSection& section, double length) {
  return 12.0 * section.shear_flexibility / (length * length);
}

ElementMatrices beam_element(const BeamSection& section, double length, double rayleigh_alpha,
                             double rayleigh_beta) {
  ElementMatrices e;
  e.kind = ElementKind::RailBeam;
  e.size = 4;
  const double L = length;
  const double phi = shear_parameter(section, L);
  const double EI = section.bending_stiffness;

  // Stiffness (Friedman & Kosmatka eq. 21):
  //   EI / (L^3 (1+Phi)) [[12, 6L, -12, 6L], [., (4+Phi)L^2, -6L, (2-Phi)L^2], [., ., 12, -6L],
  //                       [., ., ., (4+Phi)L^2]]
  const double k = EI / (L * L * L * (1.0 + phi));
  const double kww = 12.0 * k;
  const double kwt = 6.0 * L * k;
  const double ktt_near = (4.0 + phi) * L * L * k;
  const double ktt_far = (2.0 - phi) * L * L * k;
  const double stiffness[4][4] = {{kww, kwt, -kww, kwt},
                                  {kwt, ktt_near, -kwt, ktt_far},
                                  {-kww, -kwt, kww, -kwt},
                                  {kwt, ktt_far, -kwt, ktt_near}};

  // Translational consistent mass, rho A L / (210 (1+Phi)^2) times
  //   m11 = 70 Phi^2 + 147 Phi + 78,        m12 = (35 Phi^2 + 77 Phi + 44) L/4,
  //   m13 = 35 Phi^2 + 63 Phi + 27,         m14 = -(35 Phi^2 + 63 Phi + 26) L/4,
  //   m22 = (7 Phi^2 + 14 Phi + 8) L^2/4,   m24 = -(7 Phi^2 + 14 Phi + 6) L^2/4, (m23 = -m14)
  // and the rotary inertia part, rho I / (30 (1+Phi)^2 L) times
  //   r11 = 36, r12 = (3 - 15 Phi) L, r22 = (10 Phi^2 + 5 Phi + 4) L^2, r24 = (5 Phi^2 - 5 Phi - 1) L^2.
  const double p2 = phi * phi;
  const double ta = section.mass_per_length * L / (210.0 * (1.0 + phi) * (1.0 + phi));
  const double m11 = ta * (70.0 * p2 + 147.0 * phi + 78.0);
  const double m12 = ta * (35.0 * p2 + 77.0 * phi + 44.0) * L / 4.0;
  const double m13 = ta * (35.0 * p2 + 63.0 * phi + 27.0);
  const double m14 = -ta * (35.0 * p2 + 63.0 * phi + 26.0) * L / 4.0;
  const double m22 = ta * (7.0 * p2 + 14.0 * phi + 8.0) * L * L / 4.0;
  const double m24 = -ta * (7.0 * p2 + 14.0 * phi + 6.0) * L * L / 4.0;
  const double ra = section.rotary_inertia / (30.0 * (1.0 + phi) * (1.0 + phi) * L);
  const double r11 = ra * 36.0;
  const double r12 = ra * (3.0 - 15.0 * phi) * L;
  const double r22 = ra * (10.0 * p2 + 5.0 * phi + 4.0) * L * L;
  const double r24 = ra * (5.0 * p2 - 5.0 * phi - 1.0) * L * L;
  const double mass[4][4] = {{m11 + r11, m12 + r12, m13 - r11, m14 + r12},
                             {m12 + r12, m22 + r22, -m14 - r12, m24 + r24},
                             {m13 - r11, -m14 - r12, m11 + r11, -m12 - r12},
                             {m14 + r12, m24 + r24, -m12 - r12, m22 + r22}};

  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      e.K(i, j) = stiffness[i][j];
      e.M(i, j) = mass[i][j];
      e.C(i, j) = rayleigh_alpha * mass[i][j] + rayleigh_beta * stiffness[i][j];
    }
  }
  return e;
}

std::array<double, 4> beam_deflection_shape(const BeamSection& section, double length, double xi) {
  const double phi = shear_parameter(section, length);
  const double s = 1.0 / (1.0 + phi);
  const double x2 = xi * xi;
  const double x3 = x2 * xi;
  return {s * (2.0 * x3 - 3.0 * x2 - phi * xi + 1.0 + phi),
          s * length * (x3 - (2.0 + 0.5 * phi) * x2 + (1.0 + 0.5 * phi) * xi),
          -s * (2.0 * x3 - 3.0 * x2 - phi * xi), s * length * (x3 - (1.0 - 0.5 * phi) * x2 - 0.5 * phi * xi)};
}

std::array<double, 4> beam_rotation_shape(const BeamSection& section, double length, double xi) {
  const double phi = shear_parameter(section, length);
  const double s = 1.0 / (1.0 + phi);
  const double x2 = xi * xi;
  const double n1 = 6.0 * s * (x2 - xi) / length;
  return {n1, s * (3.0 * x2 - (4.0 + phi) * xi + 1.0 + phi), -n1, s * (3.0 * x2 - (2.0 - phi) * xi)};
}

double beam_interior_compliance(const BeamSection& section, double length, double xi) {
  const double L = length;
  const double a = xi * L;
  const double b = L - a;
  const double g = section.shear_flexibility;
  const double ab = a * b;
  return ab * (ab * ab + 3.0 * g * (L * L + ab) + 36.0 * g * g) /
         (3.0 * section.bending_stiffness * L * (L * L + 12.0 * g));
}

double beam_patch_compliance(const BeamSection& section, double length, double centre, double half) {
  const double L = length;
  const double g = section.shear_flexibility;
  const double ab = centre * (L - centre);
  const double h = half;
  const double shear_sum = L * L + 12.0 * g;
  const double numerator =
      2.0 * ab * (ab * ab + 3.0 * g * (L * L + ab) + 36.0 * g * g) -
      h * (2.0 * L * g * shear_sum +
           h * (4.0 * ab * (ab + 3.0 * g) -
                h * (0.4 * L * shear_sum - h * (2.0 / 3.0) * (L * L - 3.0 * ab + 3.0 * g))));
  return numerator / (6.0 * section.bending_stiffness * L * shear_sum);
}

double beam_interior_green(const BeamSection& section, double length, double x, double a) {
  const double L = length, g = section.shear_flexibility;
  if (x > a) std::swap(x, a);  // G(x, a) = G(a, x); below x <= a
  const double bracket = 3.0 * L * L * a * x + 6.0 * L * L * g - L * L * x * x - 3.0 * L * a * a * x +
                         6.0 * L * a * g - L * a * x * x - 12.0 * a * a * g + 2.0 * a * a * x * x +
                         18.0 * a * g * x + 72.0 * g * g - 12.0 * g * x * x;
  return x * (L - a) * bracket / (6.0 * section.bending_stiffness * L * (L * L + 12.0 * g));
}

namespace {

/// 6 EI L (L^2 + 12 g) times the antiderivative in a of the Green's function at x, for a >= x
/// (above) and a <= x (below); both vanish at a = 0.
double green_antiderivative_above(double L, double g, double x, double a) {
  const double c4 = -0.25 * x * (2.0 * x * x - 3.0 * L * x - 12.0 * g);
  const double c3 = x * (L * x * x - 2.0 * L * L * x - 6.0 * L * g - 6.0 * g * x);
  const double c2 = 1.5 * x * (L * L * L * x + 6.0 * L * g * x - 24.0 * g * g + 4.0 * g * x * x);
  const double c1 = -L * x * (L * L + 12.0 * g) * (x * x - 6.0 * g);
  return a * (c1 + a * (c2 + a * (c3 + a * c4)));
}
double green_antiderivative_below(double L, double g, double x, double a) {
  const double d4 = -0.25 * (x - L) * (2.0 * x * x - L * x - L * L - 12.0 * g);
  const double d3 = x * (x - L) * (L * x - L * L - 6.0 * g);
  const double d2 = 3.0 * g * (x - L) * (2.0 * x * x - L * x - L * L - 12.0 * g);
  return a * a * (d2 + a * (d3 + a * d4));
}

}  // namespace

double beam_interior_deflection(const BeamSection& section, double length, double x, double a1, double a2) {
  const double L = length, g = section.shear_flexibility;
  double integral = 0.0;
  if (a1 < x) {
    const double top = std::min(a2, x);
    integral += green_antiderivative_below(L, g, x, top) - green_antiderivative_below(L, g, x, a1);
  }
  if (a2 > x) {
    const double bottom = std::max(a1, x);
    integral += green_antiderivative_above(L, g, x, a2) - green_antiderivative_above(L, g, x, bottom);
  }
  return integral / ((a2 - a1) * 6.0 * section.bending_stiffness * L * (L * L + 12.0 * g));
}

}  // namespace dati::model
