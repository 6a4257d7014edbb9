#include "model/semi_infinite.hpp"

#include "model/input_error.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace dati::model {

double foundation_wavenumber(const EquivalentBeam& beam) {
  return std::sqrt(std::sqrt(beam.foundation_modulus / (4.0 * beam.bending_stiffness)));
}

ElementMatrices semi_infinite_end(const EquivalentBeam& beam, EndSide side) {
  if (!(beam.bending_stiffness > 0.0) || !(beam.foundation_modulus > 0.0) || !(beam.mass_per_length >= 0.0)) {
    std::ostringstream message;
    message << "semi-infinite end: EI = " << beam.bending_stiffness
            << " N m^2, k = " << beam.foundation_modulus << " N/m^2, m = " << beam.mass_per_length
            << " kg/m; needs EI > 0 and k > 0 (every support stiffness > 0) and m >= 0";
    throw InputError("", "", message.str());
  }
  ElementMatrices e;
  e.kind = ElementKind::SemiInfiniteEnd;
  e.size = 2;
  const double EI = beam.bending_stiffness;
  const double beta = foundation_wavenumber(beam);
  const double sign = side == EndSide::Right ? 1.0 : -1.0;
  e.K(0, 0) = 4.0 * EI * beta * beta * beta;  // = k / beta
  e.K(0, 1) = e.K(1, 0) = sign * 2.0 * EI * beta * beta;
  e.K(1, 1) = 2.0 * EI * beta;

  // Dashpot C_end = K_end / omega_0, omega_0 = sqrt(k / m) (docs/model.md, "Semi-infinite ends").
  // The exact end impedance of the semi-infinite beam on its foundation is K(omega) =
  // EI [[4 b^3, s 2 b^2], [s 2 b^2, 2 b]] with b^4 = (k - m omega^2) / 4 EI. Below the cut-on
  // frequency omega_0 b is real: no wave propagates and the end is a pure stiffness (here the dashpot
  // only adds omega/omega_0 of it). Above, b = lambda (1 + i) / 2 with the wavenumber
  // lambda = ((m omega^2 - k) / EI)^(1/4), and Im K / omega is the radiation dashpot
  //   (EI lambda^2 / omega) [[lambda, s], [s, 1 / lambda]],  EI lambda^2 / omega -> sqrt(EI m),
  // rank one and frequency dependent. K_end / omega_0 = sqrt(EI m) [[2 beta, s], [s, 1 / beta]]
  // (using k = 4 EI beta^4) has the high-frequency coupling term sqrt(EI m) exactly, the diagonal of
  // the radiation dashpot at lambda = 2 beta (w) and lambda = beta (theta), i.e. of waves at
  // sqrt(5) and sqrt(1.25) times omega_0, and is positive definite (det = EI m), so that every end
  // motion is damped. The reflection it leaves is measured in tests/model_semi_infinite_test.cpp.
  if (beam.mass_per_length > 0.0) {
    const double omega0 = std::sqrt(beam.foundation_modulus / beam.mass_per_length);
    for (int i = 0; i < 2; ++i) {
      for (int j = 0; j < 2; ++j) e.C(i, j) = e.K(i, j) / omega0;
    }
  }
  return e;
}

ElementMatrices clamped_end(double w_penalty, double theta_penalty) {
  ElementMatrices e;
  e.kind = ElementKind::SemiInfiniteEnd;
  e.size = 2;
  e.K(0, 0) = w_penalty;
  e.K(1, 1) = theta_penalty;
  return e;
}

}  // namespace dati::model
