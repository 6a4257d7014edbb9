#pragma once
// The per-step unilateral equations, solved exactly on their n unknowns: the wheel-rail contacts
// (Hertz or linear springs, zero force once the wheel lifts) and any other unilateral springs of
// the step (the ballast links of hanging sleepers: a spring and its dashpot that act only while the
// gap is closed).
//
// Each unknown i has a compression delta_i (m) and a force f_i = phi_i(delta_i) >= 0 (N) with phi_i
// continuous and non-decreasing, zero below a threshold (UnilateralLaw). After the step
//     delta = delta_free - A f,
// where delta_free (m) is the compression the step would give without these forces and A (m/N,
// n x n, positive definite; symmetric for the plain step, nearly so with the rail kink's inertia
// terms of docs/dynamics.md section 5) the compliance of the step at the unknowns. The solver finds
// delta with
//     F(delta) = delta - delta_free + A phi(delta) = 0
// by Newton's method (Jacobian I + A diag(phi'(delta)), non-singular since A is positive definite
// and phi' >= 0). For symmetric A, F = A grad E with the strictly convex
// E(delta) = 1/2 (delta - delta_free)^T A^-1 (delta - delta_free) + sum Phi_i(delta_i) (Phi_i' =
// phi_i): the Newton step is E's, so a backtracking line search on E makes the iteration globally
// convergent. A step is accepted when it lowers ||F||_inf; otherwise it is halved until E (built on
// the symmetric part of A) satisfies Armijo's condition. From the previous step's solution it
// converges in a few iterations. Convergence: ||F||_inf <= target * scale,
// scale = max(||delta||, ||delta_free||, ||A f||)_inf. Nothing is allocated after construction.
//
// The dense kernels are the textbook loops over row-major buffers sized in the constructor: Gaussian
// elimination with partial pivoting applied to the right-hand side as it goes, a dot-product
// Cholesky of the symmetric part, triangular solves as row sums summed left to right. Each
// evaluation of A phi(delta) evaluates the n laws once. For n = 4 and 8 (one or two cars'
// wheels) the kernels are compiled for that n.

#include <cstdint>
#include <vector>

#include "model/contact.hpp"

namespace dati::solver {

/// The force law of one unknown, f = phi(delta) >= 0:
///   Hertz:  f = coefficient delta^1.5 for delta > 0, else 0        (coefficient C_H, N/m^1.5)
///   Linear: f = max(0, coefficient delta - offset)                   (coefficient k, N/m; offset N)
/// The linear law with an offset is a spring and dashpot in one Newmark step: f = K o + C o' with
/// o' = a1 (o - o_n) - a4 o'_n - a5 o''_n gives coefficient K + a1 C and offset
/// C (a1 o_n + a4 o'_n + a5 o''_n), clipped at zero (the link pushes, never pulls).
struct UnilateralLaw {
  enum class Kind { Hertz, Linear };
  Kind kind = Kind::Linear;
  double coefficient = 0.0;  ///< > 0
  double offset = 0.0;       ///< N, Linear only

  /// The wheel-rail law of model/contact.hpp (offset 0).
  static UnilateralLaw from(const model::ContactLaw& law);

  double force(double delta) const;
  /// d phi / d delta (the right derivative at a kink).
  double stiffness(double delta) const;
  /// Phi(delta) = the integral of phi from its threshold (J).
  double energy(double delta) const;
  /// The compression at which phi = f > 0 (the inverse law).
  double compression(double force) const;
};

struct ContactSolverOptions {
  double target_residual = 1e-13;   ///< relative residual at which Newton stops
  double required_residual = 1e-8;  ///< relative residual below which a result counts as converged
  int max_iterations = 60;
};

struct ContactSolution {
  bool converged = false;
  int iterations = 0;
  double relative_residual = 0.0;  ///< ||F||_inf / scale (0 when every wheel is off the rail and scale is 0)
};

class ContactSolver {
 public:
  /// n unknowns, each with a zero linear law until set with law(i).
  explicit ContactSolver(int unknowns, ContactSolverOptions options = {});
  /// n unknowns, every one with the wheel-rail law `law`.
  ContactSolver(const model::ContactLaw& law, int contacts, ContactSolverOptions options = {});

  int contacts() const { return n_; }
  /// The law of unknown i (0 <= i < contacts()); may be changed between solves (no allocation).
  UnilateralLaw& law(int i) { return laws_[static_cast<std::size_t>(i)]; }
  const UnilateralLaw& law(int i) const { return laws_[static_cast<std::size_t>(i)]; }

  /// compliance: n x n row-major, positive definite (m/N); delta_free (m). delta: in = initial guess
  /// (e.g. the previous step's), out = solution; force out = phi(delta) (N). Throws
  /// std::runtime_error when the symmetric part of `compliance` is not positive definite.
  ContactSolution solve(const double* compliance, const double* delta_free, double* delta, double* force);

  /// F(delta) of the header comment for given delta, into residual (n). For tests.
  void residual(const double* compliance, const double* delta_free, const double* delta,
                double* residual) const;

 private:
  /// The kernels for n = N unknowns (N = 0: n_).
  template <int N>
  ContactSolution solve_sized(const double* compliance, const double* delta_free, double* delta,
                              double* force);
  template <int N>
  void residual_of(const double* compliance, const double* delta_free, const double* delta,
                   double* out) const;
  template <int N>
  double merit(const double* delta_free, const double* delta);  ///< E(delta), needs the Cholesky factor
  /// cholesky_ := the factor of (A + A^T) / 2; throws when it is not positive definite.
  template <int N>
  void factor_symmetric_part(const double* compliance);
  /// step_ := the Newton direction at delta for the residual in residual_.
  template <int N>
  void newton_direction(const double* compliance, const double* delta);
  /// grad E . step_ (needs residual_, step_ and the Cholesky factor).
  template <int N>
  double merit_slope();
  /// Backtracks along step_ from delta; true with the accepted point in trial_ and its residual in
  /// force_, false when no step of 60 halvings lowers ||F|| or E.
  template <int N>
  bool line_search(const double* compliance, const double* delta_free, const double* delta);
  /// max(||delta||, ||delta_free||, ||A phi(delta)||)_inf, with phi_ = phi(delta) (the forces of the
  /// last residual_of, which was at delta).
  template <int N>
  double scale(const double* compliance, const double* delta_free, const double* delta) const;
  /// z := L^-1 z with the Cholesky factor (z: n entries).
  template <int N>
  void lower_solve(double* z) const;
  /// phi_ := phi(delta).
  template <int N>
  void forces(const double* delta) const;

  int n_;
  ContactSolverOptions options_;
  std::vector<UnilateralLaw> laws_;
  std::vector<double> cholesky_;  ///< n x n row-major: lower Cholesky factor of (A + A^T) / 2 (upper unused)
  std::vector<double>
      jacobian_;  ///< n x n row-major: I + A D, eliminated in place (U on and above the diagonal)
  std::vector<double> force_, residual_, step_, trial_, work_;
  mutable std::vector<double> phi_;  ///< the laws' forces at the delta of the last evaluation
};

}  // namespace dati::solver
