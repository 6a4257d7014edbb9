#include "solver/newmark.hpp"

#include <cmath>

#include "model/input_error.hpp"
#include "model/input_rules.hpp"

namespace dati::solver {

namespace {
void fail(const char* key, double value, const char* allowed) {
  throw model::InputError(key, model::shown_default(value), allowed);
}
}  // namespace

Newmark::Newmark(double time_step, double beta, double gamma) : dt_(time_step), beta_(beta), gamma_(gamma) {
  if (!(time_step > 0.0) || !std::isfinite(time_step)) fail("time.step", time_step, "must be > 0 (s)");
  if (!(beta > 0.0) || !std::isfinite(beta)) fail("time.newmark_beta", beta, "must be > 0");
  if (!(gamma >= 0.0) || !std::isfinite(gamma)) fail("time.newmark_gamma", gamma, "must be >= 0");
  model::check_newmark_stability(beta, gamma);
  a0_ = 1.0 / (beta * dt_ * dt_);
  a1_ = gamma / (beta * dt_);
  a2_ = 1.0 / (beta * dt_);
  a3_ = 1.0 / (2.0 * beta) - 1.0;
  a4_ = gamma / beta - 1.0;
  a5_ = 0.5 * dt_ * (gamma / beta - 2.0);
  a6_ = dt_ * (1.0 - gamma);
  a7_ = gamma * dt_;
}

void Newmark::predictors(std::size_t n, const double* u, const double* v, const double* a,
                         double* mass_predictor, double* damping_predictor) const {
  for (std::size_t i = 0; i < n; ++i) {
    mass_predictor[i] = a0_ * u[i] + a2_ * v[i] + a3_ * a[i];
    damping_predictor[i] = a1_ * u[i] + a4_ * v[i] + a5_ * a[i];
  }
}

void Newmark::update(std::size_t n, const double* u_new, double* u, double* v, double* a) const {
  for (std::size_t i = 0; i < n; ++i) {
    const double a_new = a0_ * (u_new[i] - u[i]) - a2_ * v[i] - a3_ * a[i];
    v[i] += a6_ * a[i] + a7_ * a_new;
    a[i] = a_new;
    u[i] = u_new[i];
  }
}

}  // namespace dati::solver
