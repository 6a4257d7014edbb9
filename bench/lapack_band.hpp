#pragma once
// The LAPACK reference of the benchmark: the matrix of a MatrixStream in LAPACK's symmetric band
// storage (lower triangle, kd = the matrix's half bandwidth), Cholesky-factored by dpbtrf and solved
// by dpbtrs (one call for all right-hand sides). This is the "same matrix" the frontal solver is
// compared with in the benchmark: same stream, same DOF order, no reordering.
//
// Storage: ab is (kd + 1) x n, column-major, leading dimension kd + 1; entry A(i, j), j <= i <= j + kd
// (0-based), lives at ab[(i - j) + j (kd + 1)]. After factorize() it holds L of A = L L^T.
// Memory: 8 (kd + 1) n bytes, allocated once by the constructor.
// LAPACK's integers are 32-bit here (Debian's OpenBLAS / reference LAPACK, LP64): n, kd and
// n * nrhs must stay below 2^31 (checked, std::length_error naming the value).

#include <cstdint>
#include <vector>

#include "solver/linear_solver.hpp"

namespace dati::bench {

/// Largest |i - j| over the DOF pairs of every element of the stream (one pass). Throws
/// std::invalid_argument naming the element for a DOF outside [0, n).
std::int64_t half_bandwidth(const solver::MatrixStream& matrix);

class LapackBandCholesky {
 public:
  /// Finds kd (one stream pass) and allocates the band; does not assemble.
  explicit LapackBandCholesky(const solver::MatrixStream& matrix);

  /// Zeroes the band and sums every element's lower triangle into it (one stream pass).
  void assemble(const solver::MatrixStream& matrix);
  /// dpbtrf('L'). Throws solver::NonPositivePivot naming the DOF for info > 0, std::runtime_error for
  /// info < 0. Overwrites the band: assemble() again before the next factorize().
  void factorize();
  /// dpbtrs('L') on b, n x nrhs column-major (leading dimension n), overwritten by the solution.
  void solve(double* b, int nrhs) const;
  /// (A x)_row for an assembled, NOT factored band (after assemble(), before factorize()): the
  /// residual check of the reference solution. x: n values.
  double row_product(std::int64_t row, const double* x) const;

  std::int64_t dofs() const { return n_; }
  std::int64_t half_bandwidth() const { return kd_; }
  std::uint64_t factor_bytes() const { return band_.size() * sizeof(double); }

 private:
  const solver::MatrixStream& matrix_;  ///< for describe_dof in error messages; must outlive this
  std::int64_t n_ = 0;
  std::int64_t kd_ = 0;
  std::vector<double> band_;
};

}  // namespace dati::bench
