#pragma once
// BandSolver: the in-core variable-band (skyline, profile) LDL^T solver.
//
// Storage: the upper triangle by columns. Column j holds rows first(j) .. j contiguously, where
// first(j) is the smallest DOF sharing an element with j (the column's skyline); the diagonal entry
// is the last of the column. After factorize() the column holds L(j, i) for i < j (unit lower L,
// stored transposed) and d(j) on the diagonal: A = L D L^T, in the natural DOF order, no pivoting.
// Everything inside the skyline is stored, zeros included, so the factor has no fill outside it.
//
// Cost: memory 8 bytes per profile entry plus 16 bytes per DOF; factorize ~ sum_j h(j)^2 / 2
// multiply-adds (h = column height); solve reads the profile twice, once for all k right-hand sides.
// Failure: a pivot d(j) <= 0 or not finite throws NonPositivePivot naming DOF j (describe_dof).

#include <cstdint>
#include <vector>

#include "solver/linear_solver.hpp"

namespace dati::solver {

class BandSolver : public LinearSolver {
 public:
  BandSolver() = default;

  /// Column heights from the element stream (one pass). Throws std::invalid_argument for a DOF
  /// outside [0, dof_count()).
  void analyze(const MatrixStream& matrix) override;
  /// Assembles the stream into the skyline (one pass) and factors it in place.
  void factorize(const MatrixStream& matrix) override;
  /// rhs: n x k row-major; overwritten by the solution. Forward, diagonal, backward: each pass
  /// reads the factor once for all k columns. No allocation.
  void solve(Eigen::Ref<RhsMatrix> rhs) override;
  /// The windowed solve (LinearSolver::solve_window) on W = [first, first + rhs.rows()), natural
  /// order: forward for j in W over rows max(first, first(j)) .. j-1 of column j, the diagonal on W,
  /// backward (axpy into the same rows). Cost O(|W| x bandwidth) multiply-adds per column of rhs,
  /// no allocation. For W = [0, n) the operations are those of solve(), in the same order (bitwise
  /// equal). Throws std::logic_error before factorize(), std::invalid_argument for a window outside
  /// [0, n).
  void solve_window(Eigen::Ref<RhsMatrix> rhs, DofIndex first) override;
  bool windowed_solves() const override { return true; }
  /// factor_records_read stays 0 (the band factor is not stored in records); window figures are
  /// reset by factorize().
  SolverStatistics statistics() const override { return statistics_; }

  /// Number of stored entries (diagonal included), known after analyze.
  std::int64_t profile_entries() const { return column_start_.empty() ? 0 : column_start_.back(); }

 private:
  /// The substitutions on rows [low, high); b = row of DOF low, row stride `stride`.
  void substitute(double* b, Eigen::Index stride, Eigen::Index k, DofIndex low, DofIndex high) const;

  DofIndex n_ = 0;
  bool analyzed_ = false;
  bool factorized_ = false;
  std::vector<DofIndex> first_row_;         ///< first(j), size n
  std::vector<std::int64_t> column_start_;  ///< offset of column j in values_, size n + 1
  std::vector<double> values_;              ///< the skyline, column after column
  std::vector<double> inverse_pivot_;       ///< 1 / d(j), size n
  SolverStatistics statistics_;
};

}  // namespace dati::solver
