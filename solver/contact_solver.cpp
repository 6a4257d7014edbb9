#include "solver/contact_solver.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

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
  cholesky_.assign(n * n, 0.0);
  jacobian_.assign(n * n, 0.0);
  phi_.resize(n);
  force_.resize(n);
  residual_.resize(n);
  step_.resize(n);
  trial_.resize(n);
  work_.resize(n);
}

template <int N>
void ContactSolver::forces(const double* delta) const {
  const int n = N > 0 ? N : n_;
  for (int j = 0; j < n; ++j)
    phi_[static_cast<std::size_t>(j)] = laws_[static_cast<std::size_t>(j)].force(delta[j]);
}

template <int N>
void ContactSolver::residual_of(const double* compliance, const double* delta_free, const double* delta,
                                double* out) const {
  const int n = N > 0 ? N : n_;
  forces<N>(delta);
  const double* f = phi_.data();
  for (int i = 0; i < n; ++i) {
    double sum = delta[i] - delta_free[i];
    const double* row = compliance + static_cast<std::ptrdiff_t>(i) * n;
    for (int j = 0; j < n; ++j) sum += row[j] * f[j];
    out[i] = sum;
  }
}

template <int N>
double ContactSolver::scale(const double* compliance, const double* delta_free, const double* delta) const {
  const int n = N > 0 ? N : n_;
  double s = std::max(max_abs(delta, n), max_abs(delta_free, n));
  const double* f = phi_.data();  // phi(delta): the last residual's
  for (int i = 0; i < n; ++i) {
    double sum = 0.0;
    const double* row = compliance + static_cast<std::ptrdiff_t>(i) * n;
    for (int j = 0; j < n; ++j) sum += row[j] * f[j];
    s = std::max(s, std::abs(sum));
  }
  return s;
}

template <int N>
void ContactSolver::lower_solve(double* z) const {
  // Row form z_i = (z_i - sum_k L_ik z_k) / L_ii, summed left to right.
  const int n = N > 0 ? N : n_;
  for (int i = 0; i < n; ++i) {
    const double* row = cholesky_.data() + static_cast<std::ptrdiff_t>(i) * n;
    double sum = z[i];
    for (int k = 0; k < i; ++k) sum -= row[k] * z[k];
    z[i] = sum / row[i];
  }
}

template <int N>
double ContactSolver::merit(const double* delta_free, const double* delta) {
  const int n = N > 0 ? N : n_;
  // 1/2 y^T A^-1 y = 1/2 |L^-1 y|^2 with the Cholesky factor A = L L^T.
  double* z = work_.data();
  for (int i = 0; i < n; ++i) z[i] = delta[i] - delta_free[i];
  lower_solve<N>(z);
  double quadratic = 0.0, potential = 0.0;
  for (int i = 0; i < n; ++i) {
    quadratic += z[i] * z[i];
    potential += laws_[static_cast<std::size_t>(i)].energy(delta[i]);
  }
  return 0.5 * quadratic + potential;
}

template <int N>
void ContactSolver::factor_symmetric_part(const double* compliance) {
  // Dot-product Cholesky of S = (A + A^T) / 2, row by row: L_ij = (S_ij - sum_{k<j} L_ik L_jk) / L_jj
  // summed left to right, L_ii = sqrt(S_ii - sum_{k<i} L_ik^2).
  const int n = N > 0 ? N : n_;
  double* l = cholesky_.data();
  for (int i = 0; i < n; ++i) {
    double* row = l + static_cast<std::ptrdiff_t>(i) * n;
    for (int j = 0; j <= i; ++j) {
      const double* other = l + static_cast<std::ptrdiff_t>(j) * n;
      double sum = 0.5 * (compliance[i * n + j] + compliance[j * n + i]);
      for (int k = 0; k < j; ++k) sum -= row[k] * other[k];
      if (j < i) {
        row[j] = sum / other[j];
      } else if (!(sum > 0.0)) {
        throw std::runtime_error("ContactSolver: contact compliance not positive definite at contact " +
                                 std::to_string(i) + " (pivot " + std::to_string(sum) + " m/N)");
      } else {
        row[i] = std::sqrt(sum);
      }
    }
  }
}

template <int N>
void ContactSolver::newton_direction(const double* compliance, const double* delta) {
  // Newton step: (I + A D) p = -r, D = diag(phi'(delta)). Row-major Gaussian elimination with
  // partial pivoting (the first largest |entry| of the column), the row swaps and the forward
  // substitution applied to p as they happen, then the back substitution in row form, summed left
  // to right.
  const int n = N > 0 ? N : n_;
  double* stiffness = work_.data();
  for (int j = 0; j < n; ++j) stiffness[j] = laws_[static_cast<std::size_t>(j)].stiffness(delta[j]);
  double* m = jacobian_.data();
  double* p = step_.data();
  for (int i = 0; i < n; ++i) {
    double* row = m + static_cast<std::ptrdiff_t>(i) * n;
    const double* a = compliance + static_cast<std::ptrdiff_t>(i) * n;
    for (int j = 0; j < n; ++j) row[j] = a[j] * stiffness[j] + (i == j ? 1.0 : 0.0);
    p[i] = -residual_[static_cast<std::size_t>(i)];
  }
  for (int k = 0; k < n; ++k) {
    int pivot = k;
    for (int i = k + 1; i < n; ++i) {
      if (std::abs(m[i * n + k]) > std::abs(m[pivot * n + k])) pivot = i;
    }
    double* top = m + static_cast<std::ptrdiff_t>(k) * n;
    if (pivot != k) {
      double* other = m + static_cast<std::ptrdiff_t>(pivot) * n;
      for (int j = k; j < n; ++j) std::swap(top[j], other[j]);
      std::swap(p[k], p[pivot]);
    }
    for (int i = k + 1; i < n; ++i) {
      double* row = m + static_cast<std::ptrdiff_t>(i) * n;
      const double factor = row[k] / top[k];
      for (int j = k + 1; j < n; ++j) row[j] -= factor * top[j];
      p[i] -= factor * p[k];
    }
  }
  for (int i = n - 1; i >= 0; --i) {
    const double* row = m + static_cast<std::ptrdiff_t>(i) * n;
    double sum = p[i];
    for (int j = i + 1; j < n; ++j) sum -= row[j] * p[j];
    p[i] = sum / row[i];
  }
}

template <int N>
double ContactSolver::merit_slope() {
  // Directional derivative grad E . p with grad E = A^-1 r (L then L^T, into work_).
  const int n = N > 0 ? N : n_;
  double* z = work_.data();
  for (int i = 0; i < n; ++i) z[i] = residual_[static_cast<std::size_t>(i)];
  lower_solve<N>(z);
  const double* l = cholesky_.data();
  for (int i = n - 1; i >= 0; --i) {
    double sum = z[i];
    for (int k = i + 1; k < n; ++k) sum -= l[k * n + i] * z[k];
    z[i] = sum / l[i * n + i];
  }
  double slope = 0.0;
  for (int i = 0; i < n; ++i) slope += z[i] * step_[static_cast<std::size_t>(i)];
  return slope;
}

template <int N>
bool ContactSolver::line_search(const double* compliance, const double* delta_free, const double* delta) {
  // Accept a step that reduces the residual norm; otherwise backtrack on the convex merit E
  // (Armijo), whose decrease is guaranteed along the Newton direction. The accepted point is in
  // trial_, its residual in force_.
  const int n = N > 0 ? N : n_;
  const double* p = step_.data();
  double* trial = trial_.data();
  const double residual_norm = max_abs(residual_.data(), n);
  // The merit at delta and its slope along p, taken only once a trial fails the residual test
  // (the full Newton step mostly passes it).
  double e0 = 0.0, slope = 0.0;
  bool merit_known = false;
  double t = 1.0;
  for (int halving = 0; halving < 60; ++halving, t *= 0.5) {
    for (int i = 0; i < n; ++i) trial[i] = delta[i] + t * p[i];
    residual_of<N>(compliance, delta_free, trial, force_.data());  // force_ as scratch for the trial residual
    if (max_abs(force_.data(), n) < residual_norm) return true;
    if (!merit_known) {
      e0 = merit<N>(delta_free, delta);
      slope = merit_slope<N>();
      merit_known = true;
    }
    if (merit<N>(delta_free, trial) <= e0 + 1e-4 * t * slope) return true;
  }
  return false;
}

template <int N>
ContactSolution ContactSolver::solve_sized(const double* compliance, const double* delta_free, double* delta,
                                           double* force) {
  const int n = N > 0 ? N : n_;
  ContactSolution solution;
  if (n == 0) {
    solution.converged = true;
    return solution;
  }
  factor_symmetric_part<N>(compliance);
  double* r = residual_.data();
  // ||F|| / scale at d, right after the residual at d (whose forces scale reuses).
  const auto relative = [&](const double* d, const double* res) {
    const double s = scale<N>(compliance, delta_free, d);
    const double norm = max_abs(res, n);
    return s > 0.0 ? norm / s : norm;
  };
  residual_of<N>(compliance, delta_free, delta, r);
  double rel = relative(delta, r);
  int iteration = 0;
  for (; iteration < options_.max_iterations && rel > options_.target_residual; ++iteration) {
    newton_direction<N>(compliance, delta);
    if (!line_search<N>(compliance, delta_free, delta)) break;  // no progress possible at this precision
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

void ContactSolver::residual(const double* compliance, const double* delta_free, const double* delta,
                             double* out) const {
  residual_of<0>(compliance, delta_free, delta, out);
}

ContactSolution ContactSolver::solve(const double* compliance, const double* delta_free, double* delta,
                                     double* force) {
  // One car's four wheels, or two cars', with every loop's length known to the compiler.
  switch (n_) {
    case 4:
      return solve_sized<4>(compliance, delta_free, delta, force);
    case 8:
      return solve_sized<8>(compliance, delta_free, delta, force);
    default:
      return solve_sized<0>(compliance, delta_free, delta, force);
  }
}

}  // namespace dati::solver
