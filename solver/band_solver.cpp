#include "solver/band_solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

#include "solver/wall_clock.hpp"

namespace dati::solver {
namespace {

void check_dof(const StreamElement& element, DofIndex dof, DofIndex n) {
  if (dof < 0 || dof >= n) {
    throw std::invalid_argument("stream element " + std::to_string(element.ordinal) + " names DOF " +
                                std::to_string(dof) + ", outside [0, " + std::to_string(n) + ")");
  }
}

}  // namespace

void BandSolver::analyze(const MatrixStream& matrix) {
  const auto start = std::chrono::steady_clock::now();
  n_ = matrix.dof_count();
  analyzed_ = false;
  factorized_ = false;
  first_row_.resize(static_cast<std::size_t>(n_));
  for (DofIndex j = 0; j < n_; ++j) first_row_[static_cast<std::size_t>(j)] = j;
  const DofIndex n = n_;
  matrix.for_each([&](const StreamElement& element) {
    if (element.size <= 0) return;
    DofIndex lowest = element.dofs[0];
    for (int a = 0; a < element.size; ++a) {
      check_dof(element, element.dofs[a], n);
      lowest = std::min(lowest, element.dofs[a]);
    }
    for (int a = 0; a < element.size; ++a) {
      DofIndex& first = first_row_[static_cast<std::size_t>(element.dofs[a])];
      first = std::min(first, lowest);
    }
  });
  column_start_.resize(static_cast<std::size_t>(n_) + 1);
  column_start_[0] = 0;
  std::int64_t max_height = 0;
  for (DofIndex j = 0; j < n_; ++j) {
    const std::int64_t height = j - first_row_[static_cast<std::size_t>(j)] + 1;
    max_height = std::max(max_height, height);
    column_start_[static_cast<std::size_t>(j) + 1] = column_start_[static_cast<std::size_t>(j)] + height;
  }
  statistics_ = SolverStatistics{};
  statistics_.name = "band";
  statistics_.dofs = n_;
  statistics_.max_front = max_height;
  // Skyline values, the inverse pivots and the column offsets.
  statistics_.predicted_factor_bytes = static_cast<std::uint64_t>(profile_entries()) * sizeof(double) +
                                       static_cast<std::uint64_t>(n_) * sizeof(double) +
                                       static_cast<std::uint64_t>(n_ + 1) * sizeof(std::int64_t);
  statistics_.analyze_seconds = seconds_since(start);
  analyzed_ = true;
}

void BandSolver::factorize(const MatrixStream& matrix) {
  if (!analyzed_ || matrix.dof_count() != n_) analyze(matrix);
  factorized_ = false;
  statistics_.window_solves = 0;
  statistics_.lowest_dof_solved = -1;
  statistics_.highest_dof_solved = -1;
  statistics_.factor_records_read = 0;
  const auto start = std::chrono::steady_clock::now();
  const auto n = static_cast<std::size_t>(n_);
  values_.assign(static_cast<std::size_t>(profile_entries()), 0.0);
  inverse_pivot_.resize(n);
  const DofIndex* first = first_row_.data();
  const std::int64_t* column = column_start_.data();
  double* values = values_.data();

  // Assembly: entry (row i, column j), i <= j, lives at column[j] + (i - first[j]).
  matrix.for_each([&](const StreamElement& element) {
    const int size = element.size;
    for (int b = 0; b < size; ++b) {
      const DofIndex j = element.dofs[b];
      if (j < 0 || j >= n_) check_dof(element, j, n_);
      const std::int64_t base_j = column[j] - first[j];  // entry of row i at values[base_j + i]
      const double* element_column = element.values + static_cast<std::ptrdiff_t>(b) * size;
      for (int a = 0; a < size; ++a) {
        const DofIndex i = element.dofs[a];
        if (i > j) continue;
        if (i < first[j]) {
          throw std::logic_error("BandSolver: the stream's structure changed since analyze (element " +
                                 std::to_string(element.ordinal) + ")");
        }
        values[base_j + i] += element_column[a];
      }
    }
  });

  // Column-by-column (Crout, "active column") LDL^T. For column j, with g(i) = d(i) L(j, i):
  //   g(i) = a(i, j) - sum_{r < i} L(i, r) g(r)  for first(j) <= i < j  (r >= max(first(i), first(j)))
  //   L(j, i) = g(i) / d(i),   d(j) = a(j, j) - sum_i g(i) L(j, i).
  for (DofIndex j = 0; j < n_; ++j) {
    const DofIndex first_j = first[j];
    const std::int64_t base_j = column[j] - first_j;  // entry of row i at values[base_j + i]
    for (DofIndex i = first_j + 1; i < j; ++i) {
      const DofIndex first_i = first[i];
      const std::int64_t base_i = column[i] - first_i;
      double sum = 0.0;
      for (DofIndex r = std::max(first_i, first_j); r < i; ++r)
        sum += values[base_i + r] * values[base_j + r];
      values[base_j + i] -= sum;
    }
    double pivot = values[base_j + j];
    for (DofIndex i = first_j; i < j; ++i) {
      const double g = values[base_j + i];
      const double l = g * inverse_pivot_[static_cast<std::size_t>(i)];
      pivot -= g * l;
      values[base_j + i] = l;
    }
    if (!(pivot > 0.0) || !std::isfinite(pivot)) throw NonPositivePivot(j, pivot, matrix.describe_dof(j));
    values[base_j + j] = pivot;
    inverse_pivot_[static_cast<std::size_t>(j)] = 1.0 / pivot;
  }
  statistics_.factor_bytes = statistics_.predicted_factor_bytes;
  statistics_.factorize_seconds = seconds_since(start);
  factorized_ = true;
}

void BandSolver::substitute(double* b, Eigen::Index stride, Eigen::Index k, DofIndex low,
                            DofIndex high) const {
  // b points at DOF `low` (row r = DOF low + r). The loops are those of a full solve with every row
  // index i restricted to [low, high): for [0, n) they are exactly the full solve's operations.
  const DofIndex* first = first_row_.data();
  const std::int64_t* column = column_start_.data();
  const double* values = values_.data();
  const auto row = [b, stride, low](DofIndex dof) { return b + (dof - low) * stride; };  // dof in [low, high)
  // Forward: L y = b, row j of L is column j of the storage (contiguous rows first(j) .. j-1).
  for (DofIndex j = low; j < high; ++j) {
    const double* l = values + column[j];  // l[i - first(j)] = L(j, i)
    double* y_j = row(j);
    for (DofIndex i = std::max(low, first[j]); i < j; ++i) {
      const double l_ji = l[i - first[j]];
      const double* y_i = row(i);
      for (Eigen::Index c = 0; c < k; ++c) y_j[c] -= l_ji * y_i[c];
    }
  }
  // Diagonal: z = D^-1 y.
  for (DofIndex j = low; j < high; ++j) {
    const double inverse = inverse_pivot_[static_cast<std::size_t>(j)];
    double* z_j = row(j);
    for (Eigen::Index c = 0; c < k; ++c) z_j[c] *= inverse;
  }
  // Backward: L^T x = z, column j of the storage is row j of L^T (axpy into rows first(j) .. j-1).
  for (DofIndex j = high - 1; j >= low; --j) {
    const double* l = values + column[j];
    const double* x_j = row(j);
    for (DofIndex i = std::max(low, first[j]); i < j; ++i) {
      const double l_ji = l[i - first[j]];
      double* x_i = row(i);
      for (Eigen::Index c = 0; c < k; ++c) x_i[c] -= l_ji * x_j[c];
    }
  }
}

void BandSolver::solve(Eigen::Ref<RhsMatrix> rhs) {
  if (!factorized_) throw std::logic_error("BandSolver::solve called before factorize");
  if (rhs.rows() != n_) {
    throw std::invalid_argument("BandSolver::solve: right-hand side has " + std::to_string(rhs.rows()) +
                                " rows, the matrix " + std::to_string(n_));
  }
  const auto start = std::chrono::steady_clock::now();
  if (rhs.cols() > 0 && n_ > 0) substitute(rhs.data(), rhs.outerStride(), rhs.cols(), 0, n_);
  record_window(statistics_, 0, n_);
  statistics_.solve_seconds += seconds_since(start);
  ++statistics_.solves;
}

void BandSolver::solve_window(Eigen::Ref<RhsMatrix> rhs, DofIndex first) {
  if (!factorized_) throw std::logic_error("BandSolver::solve_window called before factorize");
  check_window("BandSolver::solve_window", first, rhs.rows(), n_);
  const auto start = std::chrono::steady_clock::now();
  const DofIndex high = first + static_cast<DofIndex>(rhs.rows());
  if (rhs.cols() > 0 && high > first) substitute(rhs.data(), rhs.outerStride(), rhs.cols(), first, high);
  record_window(statistics_, first, high);
  statistics_.solve_seconds += seconds_since(start);
  ++statistics_.solves;
  ++statistics_.window_solves;
}

}  // namespace dati::solver
