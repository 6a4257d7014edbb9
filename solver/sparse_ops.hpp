#pragma once
// Compact symmetric sparse matrices assembled once from the track's element stream, for the
// products a time step needs (M and C times the Newmark predictors) without touching the factor.
//
// Storage: the upper triangle (diagonal first in each row, then columns ascending), `count`
// matrices interleaved on one shared pattern, so one pass over the indices serves them all:
// y = sum_m A_m x_m. A track is periodic, so its rows repeat: each distinct row (its column
// offsets j - i and values) is stored once as a *row pattern*, and each row holds only the number
// of its pattern -- 4 bytes per DOF, whatever the track length (a uniform track has a few dozen
// patterns; every defect adds a few). Assembly streams the elements once to find each DOF's last
// element (4 bytes per DOF, freed) and once to accumulate the rows, closing each row at its DOF's
// last element; the values are summed in stream order, as a CSR assembly would. Products allocate
// nothing.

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
  /// Upper-triangle entries of the whole matrix (diagonal included), per matrix.
  std::int64_t nonzeros() const { return nonzeros_; }
  /// Distinct rows stored.
  std::int64_t patterns() const { return static_cast<std::int64_t>(pattern_start_.size()) - 1; }
  /// Largest column - row offset of a stored entry (the half bandwidth of the pattern).
  DofIndex bandwidth() const { return bandwidth_; }
  /// The raw arrays, for fused kernels: row i's entries are pattern entries
  /// pattern_start()[p] .. pattern_start()[p + 1] - 1 with p = row_pattern()[i], the diagonal
  /// first; entry e's column is i + offsets()[e] and matrix m's value values()[e * matrices() + m].
  const std::uint32_t* row_pattern() const { return row_pattern_.data(); }
  const std::uint32_t* pattern_start() const { return pattern_start_.data(); }
  const std::int32_t* offsets() const { return offsets_.data(); }
  const double* values() const { return values_.data(); }
  /// visit(row, values) for every stored entry of column `column` of the symmetric matrices, i.e.
  /// (column, j >= column) from its row and (i < column, column) from the rows above, in this
  /// order (rows ascending after the diagonal's row); values points to the matrices() values.
  /// O(bandwidth) rows, no allocation.
  template <typename Visit>
  void for_each_in_column(DofIndex column, Visit&& visit) const {
    const auto d = static_cast<std::size_t>(column);
    const std::uint32_t own = row_pattern_[d];
    for (std::uint32_t e = pattern_start_[own]; e < pattern_start_[own + 1]; ++e)
      visit(column + offsets_[e],
            values_.data() + static_cast<std::size_t>(e) * static_cast<std::size_t>(count_));
    const auto bandwidth = static_cast<std::size_t>(bandwidth_);
    for (std::size_t i = d > bandwidth ? d - bandwidth : 0; i < d; ++i) {
      const std::uint32_t p = row_pattern_[i];
      for (std::uint32_t e = pattern_start_[p] + 1; e < pattern_start_[p + 1]; ++e) {
        if (i + static_cast<std::size_t>(offsets_[e]) != d) continue;
        visit(static_cast<DofIndex>(i),
              values_.data() + static_cast<std::size_t>(e) * static_cast<std::size_t>(count_));
      }
    }
  }
  /// Bytes of the arrays (per-row pattern numbers, patterns), for reports.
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
  std::int64_t nonzeros_ = 0;
  std::vector<std::uint32_t> row_pattern_;    ///< size n
  std::vector<std::uint32_t> pattern_start_;  ///< size patterns + 1
  std::vector<std::int32_t> offsets_;         ///< column - row of each pattern entry; diagonal (0) first
  std::vector<double> values_;                ///< pattern entry e of matrix m at values_[e * count_ + m]
};

}  // namespace dati::solver
