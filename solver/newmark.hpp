#pragma once
// Newmark's family of time integrators (paper eq. 11) for M a + C v + K u = F, with a constant
// step dt:
//   v_{n+1} = v_n + dt [(1 - gamma) a_n + gamma a_{n+1}]
//   u_{n+1} = u_n + dt v_n + dt^2 [(1/2 - beta) a_n + beta a_{n+1}]
// In the usual constants (Bathe)
//   a0 = 1/(beta dt^2), a1 = gamma/(beta dt), a2 = 1/(beta dt), a3 = 1/(2 beta) - 1,
//   a4 = gamma/beta - 1, a5 = dt/2 (gamma/beta - 2), a6 = dt (1 - gamma), a7 = gamma dt,
// each step solves
//   (K + a0 M + a1 C) u_{n+1} = F_{n+1} + M (a0 u_n + a2 v_n + a3 a_n) + C (a1 u_n + a4 v_n + a5 a_n)
// and then
//   a_{n+1} = a0 (u_{n+1} - u_n) - a2 v_n - a3 a_n,   v_{n+1} = v_n + a6 a_n + a7 a_{n+1}.
// Average acceleration (beta 1/4, gamma 1/2) is the default: unconditionally stable, second order,
// no numerical damping. The class holds constants only; state vectors belong to the caller
// (MFEM ode style), and the vector operations allocate nothing.

#include <cstddef>

namespace dati::solver {

class Newmark {
 public:
  /// dt > 0 (s), beta > 0, gamma >= 0, and the unconditional stability of
  /// model::check_newmark_stability (gamma >= 1/2, beta >= (1/2 + gamma)^2 / 4); throws
  /// model::InputError naming time.step, time.newmark_beta or time.newmark_gamma otherwise. (The
  /// conditionally stable members of the family, linear acceleration beta = 1/6 among them, are
  /// refused: the track's highest modes are far beyond their stability limit at any usable dt.)
  Newmark(double time_step, double beta = 0.25, double gamma = 0.5);
  static Newmark average_acceleration(double time_step) { return Newmark(time_step, 0.25, 0.5); }

  double time_step() const { return dt_; }
  double beta() const { return beta_; }
  double gamma() const { return gamma_; }

  // The constants a0 .. a7 of the header comment.
  double a0() const { return a0_; }
  double a1() const { return a1_; }
  double a2() const { return a2_; }
  double a3() const { return a3_; }
  double a4() const { return a4_; }
  double a5() const { return a5_; }
  double a6() const { return a6_; }
  double a7() const { return a7_; }

  /// The predictors that multiply M and C in the effective load, over n entries:
  /// mass_predictor = a0 u + a2 v + a3 a, damping_predictor = a1 u + a4 v + a5 a.
  void predictors(std::size_t n, const double* u, const double* v, const double* a, double* mass_predictor,
                  double* damping_predictor) const;
  /// After the solve for u_new: a := a0 (u_new - u) - a2 v - a3 a, v := v + a6 a_old + a7 a_new,
  /// u := u_new, over n entries (u_new may alias nothing else).
  void update(std::size_t n, const double* u_new, double* u, double* v, double* a) const;

 private:
  double dt_, beta_, gamma_;
  double a0_, a1_, a2_, a3_, a4_, a5_, a6_, a7_;
};

}  // namespace dati::solver
