#pragma once
// Compact symmetric sparse matrices assembled once from the track's element stream, for the
// products a time step needs (M and C times the Newmark predictors) without touching the factor.
//
// Storage: the upper triangle (diagonal first in each row) in CSR with 32-bit column indices, and
// `count` matrices interleaved on one shared pattern, so one pass over the indices serves them all:
// y = sum_m A_m x_m. Everything lives in a few contiguous arrays; products allocate nothing.

#include <cstdint>
#include <span>
#include <vector>

#include "model/conventions.hpp"
#include "model/track.hpp"

namespace dati::solver {

/// How one matrix is combined from the element matrices: A = k K + c C + m M.
struct MatrixCoefficients {
  double stiffness = 0.0;
  double damping = 0.0;
  double mass = 0.0;
};

class SymmetricSparse {
 public:
  SymmetricSparse() = default;

  /// Assembles the track's element stream once per requested matrix (e.g. {M, C} = {{0,0,1},
  /// {0,1,0}}). Entries that are zero in every matrix are dropped. Throws std::length_error when the
  /// track has more DOFs than 32-bit column indices can address.
  static SymmetricSparse from_track(const model::Track& track, std::span<const MatrixCoefficients> matrices);

  DofIndex size() const { return n_; }
  int matrices() const { return count_; }
  /// Stored upper-triangle entries (diagonal included), per matrix.
  std::int64_t nonzeros() const { return static_cast<std::int64_t>(columns_.size()); }
  /// Largest column - row offset of a stored entry (the half bandwidth of the pattern).
  DofIndex bandwidth() const { return bandwidth_; }
  /// The raw CSR arrays, for fused kernels: row i's entries are row_start()[i] ..
  /// row_start()[i + 1] - 1, the diagonal first; entry e's column is columns()[e] and matrix m's
  /// value values()[e * matrices() + m].
  const std::int64_t* row_start() const { return row_start_.data(); }
  const std::int32_t* columns() const { return columns_.data(); }
  const double* values() const { return values_.data(); }
  /// Bytes of the arrays (indices and values), for reports.
  std::uint64_t bytes() const;

  /// y[i * y_stride] = sum_m (A_m x[m])_i for every row i (overwrites y's strided entries).
  /// x holds matrices() pointers to vectors of size(); y must not alias any x.
  void multiply(const double* const* x, double* y, std::size_t y_stride = 1) const;
  /// The same product with each x[m] a combination of the same `vectors` formed on the fly,
  /// x[m] = sum_k coefficients[m * vectors + k] * vector[k] -- e.g. the Newmark predictors
  /// a0 u + a2 v + a3 a (for M) and a1 u + a4 v + a5 a (for C) -- so no predictor array is written
  /// or read. Before accumulating, the first `zero_width` entries of each output row
  /// y[i * y_stride ...] are set to zero (e.g. a whole row-major right-hand side), so one pass
  /// over the output serves both. Implemented for matrices() = 2 and vectors = 3 (the time step);
  /// throws std::invalid_argument otherwise.
  void multiply_combination(const double* const* vector, int vectors, const double* coefficients, double* y,
                            std::size_t y_stride, std::size_t zero_width) const;
  /// x^T A_m x (e.g. twice the strain or kinetic energy).
  double quadratic_form(int m, const double* x) const;
  /// Entry (i, j) of matrix m (either triangle; zero outside the pattern). For tests; O(row length).
  double entry(int m, DofIndex i, DofIndex j) const;

 private:
  DofIndex n_ = 0;
  int count_ = 0;
  DofIndex bandwidth_ = 0;
  std::vector<std::int64_t> row_start_;  ///< size n + 1
  std::vector<std::int32_t> columns_;    ///< column of each stored entry; the row's diagonal first
  std::vector<double> values_;           ///< entry e of matrix m at values_[e * count_ + m]
};

}  // namespace dati::solver
