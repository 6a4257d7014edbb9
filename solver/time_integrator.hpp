#pragma once
// The time integrators of the dynamic run, for M a + C v + K u = F with a constant step dt. Each is
// Newmark's relations (solver/newmark.hpp: u, v, a at t_{n+1} from u_{n+1} and the state at t_n)
// plus where the balance is taken:
//   Newmark:            M a_{n+1} + C v_{n+1} + K u_{n+1} = F_{n+1}
//   generalized-alpha:  M a_{n+1-am} + C v_{n+1-af} + K u_{n+1-af} = F_{n+1-af},
//                       x_{n+1-a} = (1 - a) x_{n+1} + a x_n  (Chung & Hulbert 1993)
// Dividing the generalized-alpha balance by (1 - af), both read as ONE linear step
//   (K + mass M + damping C) u_{n+1} = F_{n+1} + previous (F_n - K u_n - C v_n)
//        + M (m_u u_n + m_v v_n + m_a a_n) + C (c_u u_n + c_v v_n + c_a a_n)
// with the constants of StepCoefficients (docs/dynamics.md section 11 derives them); Newmark is
// previous = 0, mass = a0, m_u.. = a0, a2, a3, c_u.. = a1, a4, a5. The effective stiffness is
// constant (factorized once per run), the unknown loads enter with weight 1 at t_{n+1} and the
// loads of t_n (contact forces, link forces) with weight `previous`; nonlinear forces (contact,
// hanging-sleeper links) are weighted like F, (1 - af) f(u_{n+1}) + af f(u_n).

#include <memory>
#include <string>

#include "model/parameters.hpp"
#include "solver/newmark.hpp"

namespace dati::solver {

/// The constants of one step of the header comment.
struct StepCoefficients {
  double mass = 0.0;                       ///< 1/s^2: effective stiffness K + mass M + damping C
  double damping = 0.0;                    ///< 1/s
  double m_u = 0.0, m_v = 0.0, m_a = 0.0;  ///< the mass predictor m_u u + m_v v + m_a a
  double c_u = 0.0, c_v = 0.0, c_a = 0.0;  ///< the damping predictor
  double previous = 0.0;                   ///< weight of F_n - K u_n - C v_n (af / (1 - af))

  /// Newmark's step (previous = 0).
  static StepCoefficients newmark(const Newmark& newmark);
};

class TimeIntegrator {
 public:
  virtual ~TimeIntegrator() = default;
  /// Newmark's relations (the update of v and a from u_{n+1}).
  virtual const Newmark& relations() const = 0;
  virtual StepCoefficients coefficients() const = 0;
  /// "newmark" or "generalized-alpha".
  virtual std::string name() const = 0;
  double time_step() const { return relations().time_step(); }
};

class NewmarkIntegrator final : public TimeIntegrator {
 public:
  explicit NewmarkIntegrator(const Newmark& newmark) : newmark_(newmark) {}
  const Newmark& relations() const override { return newmark_; }
  StepCoefficients coefficients() const override { return StepCoefficients::newmark(newmark_); }
  std::string name() const override { return "newmark"; }

 private:
  Newmark newmark_;
};

/// Chung & Hulbert's generalized-alpha with the optimal parameters for rho_infinity in [0, 1]:
/// am = (2 rho - 1) / (rho + 1), af = rho / (rho + 1), gamma = 1/2 - am + af,
/// beta = (1 - am + af)^2 / 4. Second order, unconditionally stable, spectral radius rho_infinity
/// as omega dt -> infinity; rho = 1 is the average-acceleration rule.
class GeneralizedAlpha final : public TimeIntegrator {
 public:
  /// dt > 0 (s); throws model::InputError naming time.rho_infinity outside [0, 1]
  /// (model::check_rho_infinity). Its beta and gamma satisfy beta = (1/2 + gamma)^2 / 4, the bound of
  /// model::check_newmark_stability, which its Newmark relations check.
  GeneralizedAlpha(double time_step, double rho_infinity);
  const Newmark& relations() const override { return newmark_; }
  StepCoefficients coefficients() const override;
  std::string name() const override { return "generalized-alpha"; }
  double alpha_m() const { return alpha_m_; }
  double alpha_f() const { return alpha_f_; }
  double rho_infinity() const { return rho_; }

 private:
  double rho_, alpha_m_, alpha_f_;
  Newmark newmark_;
};

/// The integrator of config.time (integrator, newmark_beta / newmark_gamma or rho_infinity).
std::unique_ptr<TimeIntegrator> make_time_integrator(const model::TimeParams& time);

}  // namespace dati::solver
