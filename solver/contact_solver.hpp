#pragma once
// The per-step wheel-rail contact equations, solved exactly on the n contact unknowns.
//
// With every force f_j = phi(delta_j) (model::ContactLaw: Hertz or linear, zero for delta <= 0),
// the compressions after the step are
//     delta = delta_free - A f,
// where delta_free (m) is the compression the step would give without contact forces and A (m/N,
// n x n, symmetric positive definite) the combined compliance of rail and vehicles at the contact
// points for this step. The solver finds delta with
//     F(delta) = delta - delta_free + A phi(delta) = 0
// by Newton's method (Jacobian I + A diag(phi'(delta)), always non-singular). F = A grad E for the
// strictly convex E(delta) = 1/2 (delta - delta_free)^T A^-1 (delta - delta_free) + sum Phi(delta_j)
// (Phi' = phi), and the Newton step is E's Newton step, so a backtracking line search on E makes the
// iteration globally convergent; from the previous step's solution it converges in a few steps.
// Convergence: ||F||_inf <= target * scale, scale = max(||delta||, ||delta_free||, ||A f||)_inf.
// Nothing is allocated after construction.

#include <cstdint>
#include <vector>

#include "model/contact.hpp"

namespace dati::solver {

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
  ContactSolver(const model::ContactLaw& law, int contacts, ContactSolverOptions options = {});

  int contacts() const { return n_; }
  /// compliance: n x n row-major, SPD (m/N); delta_free (m). delta: in = initial guess (e.g. the
  /// previous step's), out = solution; force out = phi(delta) (N). Throws std::runtime_error when
  /// `compliance` is not positive definite.
  ContactSolution solve(const double* compliance, const double* delta_free, double* delta, double* force);

  /// F(delta) of the header comment for given delta, into residual (n). For tests.
  void residual(const double* compliance, const double* delta_free, const double* delta,
                double* residual) const;

 private:
  double merit(const double* delta_free, const double* delta);  ///< E(delta), needs the Cholesky factor
  double scale(const double* compliance, const double* delta_free, const double* delta) const;

  model::ContactLaw law_;
  int n_;
  ContactSolverOptions options_;
  std::vector<double> cholesky_;  ///< lower Cholesky factor of A, row-major n x n
  std::vector<double> jacobian_;  ///< I + A D, row-major, LU in place
  std::vector<int> pivots_;
  std::vector<double> force_, residual_, step_, trial_, work_;
};

}  // namespace dati::solver
