#include "solver/contact_solver.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace dati::solver {

namespace {

double max_abs(const double* x, int n) {
  double m = 0.0;
  for (int i = 0; i < n; ++i) m = std::max(m, std::abs(x[i]));
  return m;
}

}  // namespace

UnilateralLaw UnilateralLaw::from(const model::ContactLaw& law) {
  UnilateralLaw result;
  result.kind = law.model() == model::ContactModel::Hertz ? Kind::Hertz : Kind::Linear;
  result.coefficient = law.coefficient();
  return result;
}

double UnilateralLaw::force(double delta) const {
  if (kind == Kind::Hertz) return delta > 0.0 ? coefficient * delta * std::sqrt(delta) : 0.0;
  return std::max(0.0, coefficient * delta - offset);
}

double UnilateralLaw::stiffness(double delta) const {
  if (kind == Kind::Hertz) return delta > 0.0 ? 1.5 * coefficient * std::sqrt(delta) : 0.0;
  return coefficient * delta - offset > 0.0 ? coefficient : 0.0;
}

double UnilateralLaw::energy(double delta) const {
  if (kind == Kind::Hertz) return delta > 0.0 ? 0.4 * coefficient * delta * delta * std::sqrt(delta) : 0.0;
  const double f = coefficient * delta - offset;
  return f > 0.0 ? 0.5 * f * f / coefficient : 0.0;
}

double UnilateralLaw::compression(double f) const {
  if (kind == Kind::Hertz) return f > 0.0 ? std::cbrt((f / coefficient) * (f / coefficient)) : 0.0;
  return (f + offset) / coefficient;
}

ContactSolver::ContactSolver(const model::ContactLaw& law, int contacts, ContactSolverOptions options)
    : ContactSolver(contacts, options) {
  for (UnilateralLaw& l : laws_) l = UnilateralLaw::from(law);
}

ContactSolver::ContactSolver(int contacts, ContactSolverOptions options) : n_(contacts), options_(options) {
  if (contacts < 0) throw std::invalid_argument("ContactSolver: negative contact count");
  const auto n = static_cast<std::size_t>(contacts);
  laws_.assign(n, UnilateralLaw{});
  cholesky_.resize(n * n);
  jacobian_.resize(n * n);
  pivots_.resize(n);
  force_.resize(n);
  residual_.resize(n);
  step_.resize(n);
  trial_.resize(n);
  work_.resize(n);
}

void ContactSolver::residual(const double* compliance, const double* delta_free, const double* delta,
                             double* out) const {
  for (int i = 0; i < n_; ++i) {
    double sum = delta[i] - delta_free[i];
    const double* row = compliance + static_cast<std::ptrdiff_t>(i) * n_;
    for (int j = 0; j < n_; ++j) sum += row[j] * laws_[static_cast<std::size_t>(j)].force(delta[j]);
    out[i] = sum;
  }
}

double ContactSolver::scale(const double* compliance, const double* delta_free, const double* delta) const {
  double s = std::max(max_abs(delta, n_), max_abs(delta_free, n_));
  for (int i = 0; i < n_; ++i) {
    double sum = 0.0;
    const double* row = compliance + static_cast<std::ptrdiff_t>(i) * n_;
    for (int j = 0; j < n_; ++j) sum += row[j] * laws_[static_cast<std::size_t>(j)].force(delta[j]);
    s = std::max(s, std::abs(sum));
  }
  return s;
}

double ContactSolver::merit(const double* delta_free, const double* delta) {
  // 1/2 y^T A^-1 y = 1/2 |L^-1 y|^2 with the Cholesky factor A = L L^T.
  double quadratic = 0.0, potential = 0.0;
  for (int i = 0; i < n_; ++i) {
    double z = delta[i] - delta_free[i];
    const double* row = cholesky_.data() + static_cast<std::ptrdiff_t>(i) * n_;
    for (int k = 0; k < i; ++k) z -= row[k] * work_[static_cast<std::size_t>(k)];
    z /= row[i];
    work_[static_cast<std::size_t>(i)] = z;
    quadratic += z * z;
    potential += laws_[static_cast<std::size_t>(i)].energy(delta[i]);
  }
  return 0.5 * quadratic + potential;
}

void ContactSolver::factor_symmetric_part(const double* compliance) {
  // Cholesky of the symmetric part of A (for the merit function and its gradient).
  const int n = n_;
  const auto at = [n](int i, int j) {
    return static_cast<std::size_t>(i) * static_cast<std::size_t>(n) + static_cast<std::size_t>(j);
  };
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j <= i; ++j) {
      double sum = 0.5 * (compliance[at(i, j)] + compliance[at(j, i)]);
      for (int k = 0; k < j; ++k) sum -= cholesky_[at(i, k)] * cholesky_[at(j, k)];
      if (i == j) {
        if (!(sum > 0.0)) {
          throw std::runtime_error("ContactSolver: contact compliance not positive definite at contact " +
                                   std::to_string(i) + " (pivot " + std::to_string(sum) + " m/N)");
        }
        cholesky_[at(i, i)] = std::sqrt(sum);
      } else {
        cholesky_[at(i, j)] = sum / cholesky_[at(j, j)];
      }
    }
  }
}

void ContactSolver::newton_direction(const double* compliance, const double* delta) {
  // Newton step: (I + A D) p = -r, D = diag(phi'(delta)). Gaussian elimination, partial pivoting.
  const int n = n_;
  const auto at = [n](int i, int j) {
    return static_cast<std::size_t>(i) * static_cast<std::size_t>(n) + static_cast<std::size_t>(j);
  };
  const double* r = residual_.data();
  double* p = step_.data();
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j)
      jacobian_[at(i, j)] = compliance[at(i, j)] * laws_[static_cast<std::size_t>(j)].stiffness(delta[j]) +
                            (i == j ? 1.0 : 0.0);
    p[i] = -r[i];
  }
  for (int k = 0; k < n; ++k) {
    int pivot = k;
    for (int i = k + 1; i < n; ++i) {
      if (std::abs(jacobian_[at(i, k)]) > std::abs(jacobian_[at(pivot, k)])) pivot = i;
    }
    if (pivot != k) {
      for (int j = 0; j < n; ++j) std::swap(jacobian_[at(k, j)], jacobian_[at(pivot, j)]);
      std::swap(p[k], p[pivot]);
    }
    const double diagonal = jacobian_[at(k, k)];
    for (int i = k + 1; i < n; ++i) {
      const double factor = jacobian_[at(i, k)] / diagonal;
      if (factor == 0.0) continue;
      for (int j = k + 1; j < n; ++j) jacobian_[at(i, j)] -= factor * jacobian_[at(k, j)];
      p[i] -= factor * p[k];
    }
  }
  for (int i = n - 1; i >= 0; --i) {
    double sum = p[i];
    for (int j = i + 1; j < n; ++j) sum -= jacobian_[at(i, j)] * p[j];
    p[i] = sum / jacobian_[at(i, i)];
  }
}

double ContactSolver::merit_slope() {
  // Directional derivative grad E . p with grad E = A^-1 r (two triangular solves into work_).
  const int n = n_;
  const auto at = [n](int i, int j) {
    return static_cast<std::size_t>(i) * static_cast<std::size_t>(n) + static_cast<std::size_t>(j);
  };
  const double* r = residual_.data();
  for (int i = 0; i < n; ++i) {
    double z = r[i];
    for (int k = 0; k < i; ++k) z -= cholesky_[at(i, k)] * work_[static_cast<std::size_t>(k)];
    work_[static_cast<std::size_t>(i)] = z / cholesky_[at(i, i)];
  }
  for (int i = n - 1; i >= 0; --i) {
    double z = work_[static_cast<std::size_t>(i)];
    for (int k = i + 1; k < n; ++k) z -= cholesky_[at(k, i)] * work_[static_cast<std::size_t>(k)];
    work_[static_cast<std::size_t>(i)] = z / cholesky_[at(i, i)];
  }
  double slope = 0.0;
  for (int i = 0; i < n; ++i)
    slope += work_[static_cast<std::size_t>(i)] * step_[static_cast<std::size_t>(i)];
  return slope;
}

bool ContactSolver::line_search(const double* compliance, const double* delta_free, const double* delta) {
  // Accept a step that reduces the residual norm; otherwise backtrack on the convex merit E
  // (Armijo), whose decrease is guaranteed along the Newton direction. The accepted point is in
  // trial_, its residual in force_.
  const int n = n_;
  const double* p = step_.data();
  double* trial = trial_.data();
  const double residual_norm = max_abs(residual_.data(), n);
  const double e0 = merit(delta_free, delta);
  const double slope = merit_slope();
  double t = 1.0;
  for (int halving = 0; halving < 60; ++halving, t *= 0.5) {
    for (int i = 0; i < n; ++i) trial[i] = delta[i] + t * p[i];
    residual(compliance, delta_free, trial, force_.data());  // force_ as scratch for the trial residual
    if (max_abs(force_.data(), n) < residual_norm) return true;
    if (merit(delta_free, trial) <= e0 + 1e-4 * t * slope) return true;
  }
  return false;
}

ContactSolution ContactSolver::solve(const double* compliance, const double* delta_free, double* delta,
                                     double* force) {
  const int n = n_;
  ContactSolution solution;
  if (n == 0) {
    solution.converged = true;
    return solution;
  }
  factor_symmetric_part(compliance);
  double* r = residual_.data();
  const auto relative = [&](const double* d, const double* res) {
    const double s = scale(compliance, delta_free, d);
    const double norm = max_abs(res, n);
    return s > 0.0 ? norm / s : norm;
  };
  residual(compliance, delta_free, delta, r);
  double rel = relative(delta, r);
  int iteration = 0;
  for (; iteration < options_.max_iterations && rel > options_.target_residual; ++iteration) {
    newton_direction(compliance, delta);
    if (!line_search(compliance, delta_free, delta)) break;  // no progress possible at this precision
    for (int i = 0; i < n; ++i) {
      delta[i] = trial_[static_cast<std::size_t>(i)];
      r[i] = force_[static_cast<std::size_t>(i)];
    }
    rel = relative(delta, r);
  }
  for (int i = 0; i < n; ++i) force[i] = laws_[static_cast<std::size_t>(i)].force(delta[i]);
  solution.iterations = iteration;
  solution.relative_residual = rel;
  solution.converged = rel <= options_.required_residual;
  return solution;
}

}  // namespace dati::solver
