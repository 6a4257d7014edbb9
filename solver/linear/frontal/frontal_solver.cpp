#include "solver/linear/frontal/frontal_solver.hpp"

#include <algorithm>
#include <chrono>
#include <limits>
#include <stdexcept>
#include <string>
#include <system_error>

#include "solver/linear/frontal/factorizer.hpp"
#include "solver/wall_clock.hpp"

namespace dati::solver {
FrontalSolver::FrontalSolver(FrontalOptions options) : options_(std::move(options)) {
  if (options_.memory_budget == 0) return;
  if (!options_.scratch_dir.empty()) {
    scratch_location_.path = options_.scratch_dir;  // checked by the store when it is created
  } else if (!options_.allow_tmpfs) {
    scratch_location_ = scratch::resolve_scratch_directory({});
  } else {
    std::error_code error;  // a failure is the store's to report
    scratch_location_.path = std::filesystem::temp_directory_path(error);
  }
}
FrontalSolver::~FrontalSolver() = default;

std::filesystem::path FrontalSolver::scratch_path() const {
  return store_ != nullptr ? store_->path() : std::filesystem::path{};
}

std::uint64_t FrontalSolver::store_memory_bytes() const {
  return store_ != nullptr ? store_->statistics().memory_bytes : 0;
}

std::uint64_t FrontalSolver::window_index_bytes() const {
  return window_index_.bytes();
}

void FrontalSolver::analyze(const MatrixStream& matrix) {
  const auto start = std::chrono::steady_clock::now();
  analyzed_ = false;
  factorized_ = false;
  store_.reset();
  n_ = matrix.dof_count();
  if (n_ < 0 || n_ > std::numeric_limits<std::int32_t>::max()) {
    throw std::length_error("FrontalSolver: " + std::to_string(n_) +
                            " DOFs; the factor records index DOFs with int32 (at most 2^31 - 1)");
  }
  {  // The record size: a probe store in memory mode (the layout is the same in both modes).
    scratch::StoreOptions probe;
    probe.block_bytes = options_.block_bytes;
    probe.memory_budget = 0;
    chunk_capacity_ = scratch::RecordStore(probe).max_record_bytes();
  }
  // In core one pass over all DOFs; out of core one pass per window of analysis_memory_bytes / 8.
  const DofIndex window =
      options_.memory_budget == 0
          ? std::max<DofIndex>(n_, 1)
          : std::max<DofIndex>(1, static_cast<DofIndex>(options_.analysis_memory_bytes / 8));
  frontal::find_last_appearances(matrix, window, last_);
  plan_ = frontal::plan_front(matrix, last_.bits, chunk_capacity_);

  statistics_ = SolverStatistics{};
  statistics_.name = "frontal";
  statistics_.dofs = n_;
  statistics_.max_front = static_cast<std::int64_t>(plan_.max_front);
  statistics_.predicted_factor_bytes = plan_.records.total_bytes;
  statistics_.analyze_seconds = seconds_since(start);
  solve_workspace_.batch_starts.assign(std::max<std::uint64_t>(plan_.records.batches, 1), 0);
  factorizer_ = std::make_unique<frontal::Factorizer>(plan_.max_front, last_.max_element_size);
  analyzed_ = true;
}

void FrontalSolver::factorize(const MatrixStream& matrix) {
  if (!analyzed_ || matrix.dof_count() != n_) analyze(matrix);
  factorized_ = false;
  const auto start = std::chrono::steady_clock::now();
  statistics_.factor_bytes = 0;
  statistics_.scratch_bytes_written = 0;
  statistics_.scratch_bytes_read = 0;
  statistics_.window_solves = 0;
  statistics_.lowest_dof_solved = -1;
  statistics_.highest_dof_solved = -1;
  statistics_.factor_records_read = 0;
  window_index_.clear();  // capacity kept: a refactorization allocates nothing here
  if (last_.missing_dof >= 0) {
    store_.reset();
    throw NonPositivePivot(last_.missing_dof, 0.0,
                           matrix.describe_dof(last_.missing_dof) + ", in no stream element");
  }
  scratch::StoreOptions store_options;
  store_options.directory = scratch_location_.path;
  store_options.block_bytes = options_.block_bytes;
  // The budget is a ceiling: buffers for more blocks than the factor has would never be used.
  store_options.memory_budget =
      std::min(options_.memory_budget, std::max<std::uint64_t>(1, plan_.records.chunks) *
                                           static_cast<std::uint64_t>(options_.block_bytes));
  store_options.allow_tmpfs = options_.allow_tmpfs;
  store_options.name = "dati-frontal";
  store_options.faults = options_.faults;
  try {
    if (store_ != nullptr) {
      // A refactorization reuses the store's memory (and scratch file): no fresh pages to fault.
      store_->clear();
    } else {
      store_ = std::make_unique<scratch::RecordStore>(store_options);
    }
    store_->reserve_blocks(plan_.records.chunks);  // a chunk is one record, so at most one block
    if (store_->max_record_bytes() != chunk_capacity_) {
      throw std::logic_error("FrontalSolver: the record store's record size differs between its modes");
    }
    const frontal::FactorPlan plan{&last_, &plan_.records.sizes, chunk_capacity_};
    factorizer_->run(matrix, plan, *store_, window_index_, statistics_.factor_bytes);
    store_->seal();
  } catch (...) {
    store_.reset();  // removes the scratch file
    throw;
  }
  statistics_.factorize_seconds = seconds_since(start);
  statistics_.scratch_bytes_written = store_->statistics().bytes_written;
  factorized_ = true;
}

void FrontalSolver::solve(Eigen::Ref<RhsMatrix> rhs) {
  if (!factorized_) throw std::logic_error("FrontalSolver::solve called before factorize");
  if (rhs.rows() != n_) {
    throw std::invalid_argument("FrontalSolver::solve: right-hand side has " + std::to_string(rhs.rows()) +
                                " rows, the matrix " + std::to_string(n_));
  }
  const auto start = std::chrono::steady_clock::now();
  const Eigen::Index k = rhs.cols();
  if (k > 0 && n_ > 0) {
    frontal::substitute(*store_, rhs.data(), rhs.outerStride(), k, solve_workspace_);
    statistics_.factor_records_read += 2 * window_index_.chunk_count();  // each record once per pass
  }
  record_window(statistics_, 0, n_);
  statistics_.solve_seconds += seconds_since(start);
  ++statistics_.solves;
}

void FrontalSolver::solve_window(Eigen::Ref<RhsMatrix> rhs, DofIndex first) {
  if (!factorized_) throw std::logic_error("FrontalSolver::solve_window called before factorize");
  check_window("FrontalSolver::solve_window", first, rhs.rows(), n_);
  const auto start = std::chrono::steady_clock::now();
  const DofIndex high = first + static_cast<DofIndex>(rhs.rows());
  frontal::substitute_window(*store_, window_index_, rhs.data(), rhs.outerStride(), rhs.cols(), first, high,
                             solve_workspace_, statistics_.factor_records_read);
  record_window(statistics_, first, high);
  statistics_.solve_seconds += seconds_since(start);
  ++statistics_.solves;
  ++statistics_.window_solves;
}

SolverStatistics FrontalSolver::statistics() const {
  SolverStatistics result = statistics_;
  if (store_ != nullptr) {
    result.scratch_bytes_written = store_->statistics().bytes_written;
    result.scratch_bytes_read = store_->statistics().bytes_read;
  }
  return result;
}

FactorStorage FrontalSolver::factor_storage() const {
  FactorStorage storage;
  storage.record_bytes = options_.block_bytes;
  storage.predicted_records = predicted_chunks();
  storage.record_capacity = chunk_capacity_;
  if (options_.memory_budget == 0) return storage;
  storage.out_of_core = true;
  storage.predicted_scratch_bytes = predicted_chunks() * options_.block_bytes;
  storage.directory = scratch_location_.path.string();
  storage.note = scratch_location_.note;
  return storage;
}

}  // namespace dati::solver
