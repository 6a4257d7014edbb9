#pragma once
// CholmodSolver: the SuiteSparse reference. The stream is assembled into a CHOLMOD compressed-column
// matrix holding the UPPER triangle (stype = +1; column j holds rows i <= j, sorted), then
// cholmod_l_analyze / cholmod_l_factorize / cholmod_l_solve2.
//
// Ordering: natural by default (CHOLMOD_NATURAL, no postordering) so results are reproducible and a
// failing column is the DOF itself; AMD on request. The factorization is simplicial LDL^T (CHOLMOD's
// own choice for matrices as thin as a track's); the first pivot d <= 0 or not finite in elimination
// order becomes NonPositivePivot naming the DOF (through the permutation) and its value.
// Every CHOLMOD object is owned by RAII holders and freed with the cholmod_common it was made with.
// OpenBLAS threads: CHOLMOD's simplicial path calls no BLAS; OPENBLAS_NUM_THREADS does not matter.

#include <memory>
#include <vector>

#include "solver/linear_solver.hpp"

namespace dati::solver {

struct CholmodOptions {
  enum class Ordering { Natural, Amd };
  Ordering ordering = Ordering::Natural;
};

class CholmodSolver : public LinearSolver {
 public:
  explicit CholmodSolver(CholmodOptions options = {});
  ~CholmodSolver() override;
  CholmodSolver(const CholmodSolver&) = delete;
  CholmodSolver& operator=(const CholmodSolver&) = delete;

  /// Pattern of the upper triangle from the stream, then cholmod_l_analyze (symbolic factor).
  void analyze(const MatrixStream& matrix) override;
  /// Sums the element values into the pattern and calls cholmod_l_factorize.
  void factorize(const MatrixStream& matrix) override;
  /// Copies the row-major rhs into CHOLMOD's column-major dense matrix, solves, copies back.
  /// The dense buffers and cholmod_l_solve2's workspace are kept between calls with the same k.
  void solve(Eigen::Ref<RhsMatrix> rhs) override;
  SolverStatistics statistics() const override { return statistics_; }

  struct State;  ///< CHOLMOD objects (defined in the .cpp, so cholmod.h stays private)

 private:
  CholmodOptions options_;
  std::unique_ptr<State> state_;
  SolverStatistics statistics_;
};

}  // namespace dati::solver
