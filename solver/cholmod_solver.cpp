#include "solver/cholmod_solver.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

#include <cholmod.h>

#include "solver/blas_threads.hpp"
#include "solver/wall_clock.hpp"

namespace dati::solver {
namespace {

using Index = SuiteSparse_long;

/// CHOLMOD's functions, from the library loaded on first use (dlopen): a run with the frontal or the
/// band solver never loads CHOLMOD, nor the BLAS and LAPACK it needs (loading them and resolving
/// their symbols was ~8 ms of every process's start, measured: docs/performance.md).
struct CholmodApi {
  decltype(&cholmod_l_start) start;
  decltype(&cholmod_l_finish) finish;
  decltype(&cholmod_l_allocate_sparse) allocate_sparse;
  decltype(&cholmod_l_free_sparse) free_sparse;
  decltype(&cholmod_l_allocate_dense) allocate_dense;
  decltype(&cholmod_l_free_dense) free_dense;
  decltype(&cholmod_l_analyze) analyze;
  decltype(&cholmod_l_factorize) factorize;
  decltype(&cholmod_l_free_factor) free_factor;
  decltype(&cholmod_l_solve2) solve2;
};

template <class Function>
void resolve(void* library, const char* name, Function& function) {
  void* symbol = ::dlsym(library, name);
  if (symbol == nullptr) {
    throw std::runtime_error(std::string("solver.type = cholmod: ") + DATI_CHOLMOD_LIBRARY + " has no " +
                             name);
  }
  function = reinterpret_cast<Function>(symbol);
}

const CholmodApi& cholmod() {
  static const CholmodApi api = [] {
    void* library = ::dlopen(DATI_CHOLMOD_LIBRARY, RTLD_NOW | RTLD_LOCAL);
    if (library == nullptr) {
      const char* why = ::dlerror();
      throw std::runtime_error(std::string("solver.type = cholmod: cannot load ") + DATI_CHOLMOD_LIBRARY +
                               " (" + (why != nullptr ? why : "unknown error") +
                               "); use solver.type = frontal or band, or install libsuitesparse-dev");
    }
    keep_blas_on_one_thread(library);  // OpenBLAS started its workers as it was loaded
    CholmodApi loaded{};
    resolve(library, "cholmod_l_start", loaded.start);
    resolve(library, "cholmod_l_finish", loaded.finish);
    resolve(library, "cholmod_l_allocate_sparse", loaded.allocate_sparse);
    resolve(library, "cholmod_l_free_sparse", loaded.free_sparse);
    resolve(library, "cholmod_l_allocate_dense", loaded.allocate_dense);
    resolve(library, "cholmod_l_free_dense", loaded.free_dense);
    resolve(library, "cholmod_l_analyze", loaded.analyze);
    resolve(library, "cholmod_l_factorize", loaded.factorize);
    resolve(library, "cholmod_l_free_factor", loaded.free_factor);
    resolve(library, "cholmod_l_solve2", loaded.solve2);
    return loaded;  // the library stays loaded for the process's life
  }();
  return api;
}

void check_dof(const StreamElement& element, DofIndex dof, DofIndex n) {
  if (dof < 0 || dof >= n) {
    throw std::invalid_argument("stream element " + std::to_string(element.ordinal) + " names DOF " +
                                std::to_string(dof) + ", outside [0, " + std::to_string(n) + ")");
  }
}

}  // namespace

/// The cholmod_common and every object made with it. Destruction frees the objects, then finishes
/// the common.
struct CholmodSolver::State {
  cholmod_common common{};
  cholmod_sparse* matrix = nullptr;  ///< upper triangle, pattern fixed by analyze
  cholmod_factor* factor = nullptr;
  cholmod_dense* rhs = nullptr;       ///< n x k, column-major
  cholmod_dense* solution = nullptr;  ///< cholmod_l_solve2's X, Y, E: reused between calls
  cholmod_dense* work_y = nullptr;
  cholmod_dense* work_e = nullptr;
  bool factorized = false;
  DofIndex n = 0;

  State() {
    if (!cholmod().start(&common)) throw std::runtime_error("cholmod_l_start failed");
    common.print = 0;  // CHOLMOD prints nothing; every failure is reported through the status
  }
  ~State() {
    free_dense_buffers();
    if (factor != nullptr) cholmod().free_factor(&factor, &common);
    if (matrix != nullptr) cholmod().free_sparse(&matrix, &common);
    cholmod().finish(&common);
  }
  State(const State&) = delete;
  State& operator=(const State&) = delete;

  void free_dense_buffers() {
    if (rhs != nullptr) cholmod().free_dense(&rhs, &common);
    if (solution != nullptr) cholmod().free_dense(&solution, &common);
    if (work_y != nullptr) cholmod().free_dense(&work_y, &common);
    if (work_e != nullptr) cholmod().free_dense(&work_e, &common);
  }

  void check_status(const char* call) const {
    if (common.status < CHOLMOD_OK) {
      throw std::runtime_error(std::string(call) + " failed with CHOLMOD status " +
                               std::to_string(common.status) +
                               (common.status == CHOLMOD_OUT_OF_MEMORY ? " (out of memory)" : ""));
    }
  }
};

CholmodSolver::CholmodSolver(CholmodOptions options) : options_(options), state_(std::make_unique<State>()) {
  cholmod_common& c = state_->common;
  c.nmethods = 1;
  c.method[0].ordering =
      options_.ordering == CholmodOptions::Ordering::Natural ? CHOLMOD_NATURAL : CHOLMOD_AMD;
  c.postorder = options_.ordering == CholmodOptions::Ordering::Natural ? 0 : 1;  // natural means natural
  c.supernodal = CHOLMOD_SIMPLICIAL;
  c.final_ll = 0;  // LDL^T: D is kept, so a bad pivot can be named with its value
}

CholmodSolver::~CholmodSolver() = default;

void CholmodSolver::analyze(const MatrixStream& stream) {
  const auto start = std::chrono::steady_clock::now();
  State& s = *state_;
  s.factorized = false;
  s.free_dense_buffers();
  if (s.factor != nullptr) cholmod().free_factor(&s.factor, &s.common);
  if (s.matrix != nullptr) cholmod().free_sparse(&s.matrix, &s.common);
  const DofIndex n = stream.dof_count();
  s.n = n;

  // Pattern of the upper triangle: count (with duplicates), fill, then sort and deduplicate each column.
  std::vector<Index> start_of(static_cast<std::size_t>(n) + 1, 0);
  stream.for_each([&](const StreamElement& element) {
    for (int b = 0; b < element.size; ++b) {
      const DofIndex j = element.dofs[b];
      check_dof(element, j, n);
      for (int a = 0; a < element.size; ++a) {
        if (element.dofs[a] <= j) ++start_of[static_cast<std::size_t>(j) + 1];
      }
    }
  });
  for (DofIndex j = 0; j < n; ++j) {  // every column holds its diagonal, even a DOF in no element
    ++start_of[static_cast<std::size_t>(j) + 1];
  }
  for (DofIndex j = 0; j < n; ++j)
    start_of[static_cast<std::size_t>(j) + 1] += start_of[static_cast<std::size_t>(j)];
  std::vector<Index> rows(static_cast<std::size_t>(start_of.back()));
  std::vector<Index> fill(start_of.begin(), start_of.end() - 1);
  for (DofIndex j = 0; j < n; ++j) rows[static_cast<std::size_t>(fill[static_cast<std::size_t>(j)]++)] = j;
  stream.for_each([&](const StreamElement& element) {
    for (int b = 0; b < element.size; ++b) {
      const DofIndex j = element.dofs[b];
      for (int a = 0; a < element.size; ++a) {
        if (element.dofs[a] <= j)
          rows[static_cast<std::size_t>(fill[static_cast<std::size_t>(j)]++)] = element.dofs[a];
      }
    }
  });
  Index unique = 0;
  std::vector<Index> column(static_cast<std::size_t>(n) + 1, 0);
  for (DofIndex j = 0; j < n; ++j) {
    const auto first = rows.begin() + start_of[static_cast<std::size_t>(j)];
    const auto last = rows.begin() + start_of[static_cast<std::size_t>(j) + 1];
    std::sort(first, last);
    const auto end = std::unique(first, last);
    for (auto it = first; it != end; ++it) rows[static_cast<std::size_t>(unique++)] = *it;
    column[static_cast<std::size_t>(j) + 1] = unique;
  }

  s.matrix = cholmod().allocate_sparse(static_cast<std::size_t>(n), static_cast<std::size_t>(n),
                                       static_cast<std::size_t>(std::max<Index>(unique, 1)), 1, 1, 1,
                                       CHOLMOD_REAL, &s.common);
  s.check_status("cholmod_l_allocate_sparse");
  if (s.matrix == nullptr) throw std::runtime_error("cholmod_l_allocate_sparse returned no matrix");
  std::copy(column.begin(), column.end(), static_cast<Index*>(s.matrix->p));
  std::copy(rows.begin(), rows.begin() + unique, static_cast<Index*>(s.matrix->i));
  std::fill_n(static_cast<double*>(s.matrix->x), std::max<Index>(unique, 1), 0.0);

  s.factor = cholmod().analyze(s.matrix, &s.common);
  s.check_status("cholmod_l_analyze");
  if (s.factor == nullptr) throw std::runtime_error("cholmod_l_analyze returned no factor");

  statistics_ = SolverStatistics{};
  statistics_.name = "cholmod";
  statistics_.dofs = n;
  const auto* column_count = static_cast<const Index*>(s.factor->ColCount);
  for (DofIndex j = 0; j < n; ++j)
    statistics_.max_front = std::max<std::int64_t>(statistics_.max_front, column_count[j]);
  // L's values and row indices, its column pointers and counts.
  const auto lnz = static_cast<std::uint64_t>(s.common.lnz);
  statistics_.predicted_factor_bytes =
      lnz * (sizeof(double) + sizeof(Index)) + 3 * static_cast<std::uint64_t>(n + 1) * sizeof(Index);
  statistics_.analyze_seconds = seconds_since(start);
}

void CholmodSolver::factorize(const MatrixStream& stream) {
  State& s = *state_;
  if (s.factor == nullptr || stream.dof_count() != s.n) analyze(stream);
  s.factorized = false;
  const auto start = std::chrono::steady_clock::now();
  const auto* column = static_cast<const Index*>(s.matrix->p);
  const auto* rows = static_cast<const Index*>(s.matrix->i);
  auto* values = static_cast<double*>(s.matrix->x);
  std::fill_n(values, column[s.n], 0.0);
  const DofIndex n = s.n;
  stream.for_each([&](const StreamElement& element) {
    for (int b = 0; b < element.size; ++b) {
      const DofIndex j = element.dofs[b];
      if (j < 0 || j >= n) check_dof(element, j, n);
      const Index* first = rows + column[j];
      const Index* last = rows + column[j + 1];
      for (int a = 0; a < element.size; ++a) {
        const DofIndex i = element.dofs[a];
        if (i > j) continue;
        const Index* at = std::lower_bound(first, last, static_cast<Index>(i));
        if (at == last || *at != i) {
          throw std::logic_error("CholmodSolver: the stream's structure changed since analyze (element " +
                                 std::to_string(element.ordinal) + ")");
        }
        values[at - rows] += element.values[a + b * element.size];
      }
    }
  });

  cholmod().factorize(s.matrix, s.factor, &s.common);
  if (s.common.status != CHOLMOD_NOT_POSDEF) s.check_status("cholmod_l_factorize");
  // Simplicial LDL^T stops only at an exactly zero pivot (L->minor); a negative or non-finite d
  // does not stop it. The first bad pivot in elimination order is the first column whose D entry
  // (the first entry of the column) is <= 0 or not finite, or else `minor`.
  const auto* lp = static_cast<const Index*>(s.factor->p);
  const auto* lx = static_cast<const double*>(s.factor->x);
  const auto minor = static_cast<DofIndex>(s.factor->minor);
  for (DofIndex k = 0; k < n; ++k) {
    const double pivot = lx[lp[k]];
    if (k == minor || !(pivot > 0.0) || !std::isfinite(pivot)) {
      const auto* perm = static_cast<const Index*>(s.factor->Perm);
      const DofIndex dof = perm != nullptr ? perm[k] : k;
      throw NonPositivePivot(dof, pivot, stream.describe_dof(dof));
    }
  }
  statistics_.factor_bytes = static_cast<std::uint64_t>(s.factor->nzmax) * (sizeof(double) + sizeof(Index)) +
                             3 * static_cast<std::uint64_t>(n + 1) * sizeof(Index);
  statistics_.factorize_seconds = seconds_since(start);
  s.factorized = true;
}

void CholmodSolver::solve(Eigen::Ref<RhsMatrix> rhs) {
  State& s = *state_;
  if (!s.factorized) throw std::logic_error("CholmodSolver::solve called before factorize");
  if (rhs.rows() != s.n) {
    throw std::invalid_argument("CholmodSolver::solve: right-hand side has " + std::to_string(rhs.rows()) +
                                " rows, the matrix " + std::to_string(s.n));
  }
  const auto start = std::chrono::steady_clock::now();
  const Eigen::Index k = rhs.cols();
  const auto n = static_cast<Eigen::Index>(s.n);
  if (k > 0 && n > 0) {
    if (s.rhs == nullptr || static_cast<Eigen::Index>(s.rhs->ncol) != k) {
      s.free_dense_buffers();
      s.rhs = cholmod().allocate_dense(static_cast<std::size_t>(n), static_cast<std::size_t>(k),
                                       static_cast<std::size_t>(n), CHOLMOD_REAL, &s.common);
      s.check_status("cholmod_l_allocate_dense");
    }
    auto* b = static_cast<double*>(s.rhs->x);
    const Eigen::Index stride = rhs.outerStride();
    const double* source = rhs.data();
    for (Eigen::Index i = 0; i < n; ++i) {
      for (Eigen::Index c = 0; c < k; ++c) b[i + c * n] = source[i * stride + c];
    }
    if (!cholmod().solve2(CHOLMOD_A, s.factor, s.rhs, nullptr, &s.solution, nullptr, &s.work_y, &s.work_e,
                          &s.common)) {
      s.check_status("cholmod_l_solve2");
      throw std::runtime_error("cholmod_l_solve2 failed");
    }
    const auto* x = static_cast<const double*>(s.solution->x);
    double* target = rhs.data();
    for (Eigen::Index i = 0; i < n; ++i) {
      for (Eigen::Index c = 0; c < k; ++c) target[i * stride + c] = x[i + c * n];
    }
  }
  statistics_.solve_seconds += seconds_since(start);
  ++statistics_.solves;
}

}  // namespace dati::solver
