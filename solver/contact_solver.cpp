#include "solver/contact_solver.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace dati::solver {

namespace {

using RowMajorMap = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>;
using VectorMap = Eigen::Map<Eigen::VectorXd>;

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
  cholesky_.setZero(contacts, contacts);
  jacobian_.setZero(contacts, contacts);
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

void ContactSolver::lower_solve(double* z) const {
  // Column axpys: entry i receives its updates in the order k = 0 .. i-1, then the division, as in
  // the row form z_i = (z_i - sum_k L_ik z_k) / L_ii summed left to right. (Eigen's
  // triangularView<Lower>().solve switches to a gemv beyond its 8-wide panels, which adds a summed
  // block product instead.)
  VectorMap x(z, n_);
  for (int k = 0; k < n_; ++k) {
    x(k) /= cholesky_(k, k);
    const int rest = n_ - k - 1;
    if (rest > 0) x.tail(rest) -= x(k) * cholesky_.col(k).tail(rest);
  }
}

double ContactSolver::merit(const double* delta_free, const double* delta) {
  // 1/2 y^T A^-1 y = 1/2 |L^-1 y|^2 with the Cholesky factor A = L L^T.
  double* z = work_.data();
  for (int i = 0; i < n_; ++i) z[i] = delta[i] - delta_free[i];
  lower_solve(z);
  double quadratic = 0.0, potential = 0.0;
  for (int i = 0; i < n_; ++i) {
    quadratic += z[i] * z[i];
    potential += laws_[static_cast<std::size_t>(i)].energy(delta[i]);
  }
  return 0.5 * quadratic + potential;
}

void ContactSolver::factor_symmetric_part(const double* compliance) {
  // Right-looking Cholesky of S = (A + A^T) / 2: each entry receives the rank-1 updates of the
  // pivots before it in pivot order, then one division, which is entry for entry the arithmetic of
  // the dot-product form. Eigen's LLT is not used: its unblocked kernel subtracts a summed
  // squaredNorm and a gemv, which rounds differently (results would not be bitwise reproducible).
  const int n = n_;
  const RowMajorMap a(compliance, n, n);
  cholesky_.triangularView<Eigen::Lower>() = 0.5 * (a + a.transpose());
  for (int k = 0; k < n; ++k) {
    const double pivot = cholesky_(k, k);
    if (!(pivot > 0.0)) {
      throw std::runtime_error("ContactSolver: contact compliance not positive definite at contact " +
                               std::to_string(k) + " (pivot " + std::to_string(pivot) + " m/N)");
    }
    const double diagonal = std::sqrt(pivot);
    cholesky_(k, k) = diagonal;
    const int rest = n - k - 1;
    if (rest == 0) break;
    cholesky_.col(k).tail(rest) /= diagonal;
    cholesky_.bottomRightCorner(rest, rest)
        .selfadjointView<Eigen::Lower>()
        .rankUpdate(cholesky_.col(k).tail(rest), -1.0);
  }
}

void ContactSolver::newton_direction(const double* compliance, const double* delta) {
  // Newton step: (I + A D) p = -r, D = diag(phi'(delta)). Right-looking LU with partial pivoting
  // (first largest |entry| of the column; one division per multiplier and one rank-1 update per
  // pivot, the arithmetic of Eigen's unblocked PartialPivLU kernel), the row swaps and the forward
  // substitution applied to p as they happen. Eigen::PartialPivLU itself is not used: above 16
  // unknowns it factors in blocks (a gemm on the trailing matrix) and its solve() works in 8-wide
  // panels with gemv and back-substitutes bottom-up, which all sum in another order (results would
  // not be bitwise reproducible).
  const int n = n_;
  VectorMap stiffness(work_.data(), n);
  for (int j = 0; j < n; ++j) stiffness(j) = laws_[static_cast<std::size_t>(j)].stiffness(delta[j]);
  jacobian_ = RowMajorMap(compliance, n, n) * stiffness.asDiagonal() + Eigen::MatrixXd::Identity(n, n);
  VectorMap p(step_.data(), n);
  p = -VectorMap(residual_.data(), n);
  for (int k = 0; k < n; ++k) {
    Eigen::Index pivot = 0;
    jacobian_.col(k).tail(n - k).cwiseAbs().maxCoeff(&pivot);
    pivot += k;
    if (pivot != k) {
      jacobian_.row(k).swap(jacobian_.row(pivot));
      std::swap(p(k), p(pivot));
    }
    const int rest = n - k - 1;
    if (rest == 0) break;
    auto multipliers = jacobian_.col(k).tail(rest);
    multipliers /= jacobian_(k, k);
    jacobian_.bottomRightCorner(rest, rest).noalias() -= multipliers * jacobian_.row(k).tail(rest);
    p.tail(rest) -= p(k) * multipliers;
  }
  // Back substitution in row form, summed left to right (Eigen's upper-triangular solves subtract
  // bottom-up, column-major, or a summed dot product, row-major).
  for (int i = n - 1; i >= 0; --i) {
    double sum = p(i);
    for (int j = i + 1; j < n; ++j) sum -= jacobian_(i, j) * p(j);
    p(i) = sum / jacobian_(i, i);
  }
}

double ContactSolver::merit_slope() {
  // Directional derivative grad E . p with grad E = A^-1 r (L then L^T, into work_).
  const int n = n_;
  double* z = work_.data();
  for (int i = 0; i < n; ++i) z[i] = residual_[static_cast<std::size_t>(i)];
  lower_solve(z);
  for (int i = n - 1; i >= 0; --i) {
    double sum = z[i];
    for (int k = i + 1; k < n; ++k) sum -= cholesky_(k, i) * z[k];
    z[i] = sum / cholesky_(i, i);
  }
  double slope = 0.0;
  for (int i = 0; i < n; ++i) slope += z[i] * step_[static_cast<std::size_t>(i)];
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
