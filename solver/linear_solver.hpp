#pragma once
// One interface, several solvers: analyze the element stream (front width, last appearance of each
// DOF, predicted factor size), factorize the symmetric positive definite matrix it assembles to
// (LDL^T without pivoting), solve for several right-hand sides in one pass over the factor.
// Implementations: FrontalSolver (in core or out of core), BandSolver (in-core variable band,
// skyline), CholmodSolver (SuiteSparse reference).

#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>

#include <Eigen/Core>

#include "model/conventions.hpp"
#include "model/parameters.hpp"

namespace dati::solver {

/// One element of a symmetric matrix's element stream: values is size x size, column-major,
/// symmetric (both triangles filled); dofs[0..size) are global DOF indices. Views are valid only
/// during the visit call.
struct StreamElement {
  int size = 0;
  const DofIndex* dofs = nullptr;
  const double* values = nullptr;
  std::int64_t ordinal = 0;  ///< position in the stream, for messages
};

/// A symmetric matrix given as a sum of element matrices in a fixed order. The stream can be
/// replayed (analyze, then factorize) and must give the same elements in the same order each time.
class MatrixStream {
 public:
  virtual ~MatrixStream() = default;
  virtual DofIndex dof_count() const = 0;
  virtual void for_each(const std::function<void(const StreamElement&)>& visit) const = 0;
  /// What a DOF is, for error messages ("rail node 3 deflection", "sleeper 7").
  virtual std::string describe_dof(DofIndex dof) const { return "DOF " + std::to_string(dof); }
};

/// Right-hand sides and solutions: n x k, row-major, so that the k values of one DOF are contiguous
/// and one pass over the factor serves all k columns.
using RhsMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// Figures a solver reports after analyze / factorize / solve.
struct SolverStatistics {
  std::string name;  ///< "frontal", "band", "cholmod"
  DofIndex dofs = 0;
  std::int64_t max_front = 0;                ///< widest front (frontal), max column height (band)
  std::uint64_t predicted_factor_bytes = 0;  ///< from analyze
  std::uint64_t factor_bytes = 0;            ///< actually stored
  std::uint64_t scratch_bytes_written = 0;
  std::uint64_t scratch_bytes_read = 0;
  double analyze_seconds = 0.0;
  double factorize_seconds = 0.0;
  double solve_seconds = 0.0;  ///< accumulated over all solve() and solve_window() calls
  std::int64_t solves = 0;     ///< number of solve() and solve_window() calls
  // Windowed solves since the last factorize() (solve_window; a full solve() counts as the window
  // [0, dofs)): the union of the windows, and the factor records read (frontal: one record = one
  // scratch block; each read of a record by a solve counts once, in memory and out of core).
  std::int64_t window_solves = 0;
  DofIndex lowest_dof_solved = -1;   ///< smallest DOF of any window, -1 before the first solve
  DofIndex highest_dof_solved = -1;  ///< largest DOF of any window
  std::uint64_t factor_records_read = 0;
};

/// A non-positive (or non-finite) pivot: the matrix is not positive definite, a modelling error.
/// what() reads "non-positive pivot -320000 at DOF 17 (sleeper 4)"; with a stream element (frontal
/// solver) it adds ", eliminated after stream element 52". what_dof is MatrixStream::describe_dof.
class NonPositivePivot : public std::runtime_error {
 public:
  NonPositivePivot(DofIndex dof, double pivot, const std::string& what_dof);
  /// element: ordinal of the stream element after whose assembly the DOF was eliminated.
  NonPositivePivot(DofIndex dof, double pivot, const std::string& what_dof, std::int64_t element);
  DofIndex dof() const { return dof_; }
  double pivot() const { return pivot_; }
  /// Stream element ordinal, or -1 when the solver does not eliminate element by element.
  std::int64_t element() const { return element_; }

 private:
  DofIndex dof_;
  double pivot_;
  std::int64_t element_ = -1;
};

/// Where a solver keeps its factor when the factor goes out of core (the frontal solver with a memory
/// budget); all zero / empty for a factor in memory.
struct FactorStorage {
  bool out_of_core = false;
  std::uint64_t record_bytes = 0;             ///< bytes of one stored record (a scratch block)
  std::uint64_t record_capacity = 0;          ///< bytes of factor one record holds, after analyze()
  std::uint64_t predicted_records = 0;        ///< records (chunks) of the factor, after analyze()
  std::uint64_t predicted_scratch_bytes = 0;  ///< bytes the scratch file will hold, after analyze()
  std::string directory;                      ///< where the scratch file goes
  std::string note;  ///< one line when the directory was chosen for the user (tmpfs fallback), else empty
};

class LinearSolver {
 public:
  virtual ~LinearSolver() = default;
  /// Structure only: may be called once; factorize() calls it if it was not.
  virtual void analyze(const MatrixStream& matrix) = 0;
  /// Numerical factorization. Throws NonPositivePivot naming the DOF.
  virtual void factorize(const MatrixStream& matrix) = 0;
  /// Overwrites rhs (n x k) with the solution. No allocation after the first call with this k.
  virtual void solve(Eigen::Ref<RhsMatrix> rhs) = 0;
  /// The windowed solve (docs/solvers.md "Windowed solves"): rhs row r is DOF first + r,
  /// for the window W = [first, first + rhs.rows()) inside [0, n). Solves L_W D_W L_W^T x_W = b_W,
  /// where L_W is the factor's principal submatrix on W (in the solver's elimination order): the
  /// substitutions run over W only, b outside W is taken as zero and x outside W is not computed.
  /// When the exact solution x = A^-1 b decays below a tolerance within W (b concentrated well inside
  /// W), x_W equals it to that tolerance. Cost and factor reads follow the window, not n, for the
  /// solvers with windowed_solves(); the others (CHOLMOD, the reference) solve the whole system in
  /// an n x k temporary and return its window. No allocation after the first call with this k
  /// (windowed solvers). Throws std::invalid_argument for a window outside [0, n).
  virtual void solve_window(Eigen::Ref<RhsMatrix> rhs, DofIndex first);
  /// True when solve_window costs O(window) (frontal, band); false when it is a full solve.
  virtual bool windowed_solves() const { return false; }
  virtual SolverStatistics statistics() const = 0;
  /// Where the factor is kept; the default: in memory.
  virtual FactorStorage factor_storage() const { return {}; }
};

/// For the solvers' solve_window (allocates nothing unless it throws): throws std::invalid_argument "<who>:
/// window [first, first + rows) outside the matrix's n DOFs" unless 0 <= first and first + rows <= n.
void check_window(const char* who, DofIndex first, Eigen::Index rows, DofIndex n);

/// Widens statistics.lowest_dof_solved / highest_dof_solved to include [low, high) (empty: no change).
void record_window(SolverStatistics& statistics, DofIndex low, DofIndex high);

/// The factory: solver type, scratch directory and memory budget from [solver].
std::unique_ptr<LinearSolver> make_linear_solver(const model::SolverParams& params);

}  // namespace dati::solver
