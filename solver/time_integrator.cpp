#include "solver/time_integrator.hpp"

#include <cmath>

#include "model/input_rules.hpp"

namespace dati::solver {

namespace {

double checked_rho(double rho) {
  model::check_rho_infinity(rho);
  return rho;
}

}  // namespace

StepCoefficients StepCoefficients::newmark(const Newmark& newmark) {
  StepCoefficients c;
  c.mass = newmark.a0();
  c.damping = newmark.a1();
  c.m_u = newmark.a0();
  c.m_v = newmark.a2();
  c.m_a = newmark.a3();
  c.c_u = newmark.a1();
  c.c_v = newmark.a4();
  c.c_a = newmark.a5();
  c.previous = 0.0;
  return c;
}

GeneralizedAlpha::GeneralizedAlpha(double time_step, double rho_infinity)
    : rho_(checked_rho(rho_infinity)),
      alpha_m_((2.0 * rho_ - 1.0) / (rho_ + 1.0)),
      alpha_f_(rho_ / (rho_ + 1.0)),
      newmark_(time_step, 0.25 * (1.0 - alpha_m_ + alpha_f_) * (1.0 - alpha_m_ + alpha_f_),
               0.5 - alpha_m_ + alpha_f_) {}

StepCoefficients GeneralizedAlpha::coefficients() const {
  // (1 - am) M a_{n+1} + am M a_n + (1 - af) (C v_{n+1} + K u_{n+1}) + af (C v_n + K u_n)
  //   = (1 - af) F_{n+1} + af F_n, divided by (1 - af), with a_{n+1} = a0 (u_{n+1} - u_n) - a2 v_n
  // - a3 a_n and v_{n+1} = a1 (u_{n+1} - u_n) - a4 v_n - a5 a_n (docs/dynamics.md section 11).
  const Newmark& n = newmark_;
  const double w = (1.0 - alpha_m_) / (1.0 - alpha_f_);
  StepCoefficients c;
  c.mass = w * n.a0();
  c.damping = n.a1();
  c.m_u = w * n.a0();
  c.m_v = w * n.a2();
  c.m_a = w * n.a3() - alpha_m_ / (1.0 - alpha_f_);
  c.c_u = n.a1();
  c.c_v = n.a4();
  c.c_a = n.a5();
  c.previous = alpha_f_ / (1.0 - alpha_f_);
  return c;
}

std::unique_ptr<TimeIntegrator> make_time_integrator(const model::TimeParams& time) {
  if (time.integrator == model::TimeIntegratorType::GeneralizedAlpha)
    return std::make_unique<GeneralizedAlpha>(time.step, time.rho_infinity);
  return std::make_unique<NewmarkIntegrator>(Newmark(time.step, time.newmark_beta, time.newmark_gamma));
}

}  // namespace dati::solver
