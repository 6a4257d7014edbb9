#pragma once
// FrontalSolver: the out-of-core frontal LDL^T solver (docs/solvers.md). This is its face
// (analyze / factorize / solve / solve_window / statistics), composing the layers beside it:
//   factor_format.hpp        what a batch of a factor record holds, and reading it
//   batch_plan.hpp           how eliminations are split into batches and packed into records
//   front_index.hpp          which front slot holds a DOF
//   last_appearance.{hpp,cpp} the element after which each DOF is fully summed (analyze, pass 1)
//   front_plan.{hpp,cpp}     the front's width and the exact records (analyze, pass 2)
//   elimination_kernels.hpp  assembly into the front and the per-pivot elimination
//   window_index.{hpp,cpp}   the index of groups of batches that windowed solves search
//   factorizer.{hpp,cpp}     the factorization: the front, batches written into the records
//   substitution_kernels.hpp forward/backward substitution over one record's bytes
//   substitution.{hpp,cpp}   the passes over the stored factor, full and windowed
// Each file includes only files above it in this list (and solver/linear_solver.hpp, scratch/).
//
// analyze   one pass over the element stream per window of DOFs finds each DOF's last appearance
//           (kept as one bit per element DOF, ~1 byte per element); one more pass simulates the
//           front: its maximum width and the exact number of factor bytes.
// factorize elements are assembled one by one into a small dense front (max_front^2 doubles); after
//           each element, the DOFs it was the last to touch are fully summed and are eliminated at
//           once (LDL^T, no pivoting, in the element's DOF order), their pivot data appended to a
//           scratch::RecordStore; the global matrix never exists.
// solve     forward pass over the records in order (L y = b, then z = D^-1 y per pivot), backward
//           pass in reverse (L^T x = z), all k right-hand sides in the same pass.
//
// Factor record layout: one store record = one "chunk" of consecutive batches (the pivots eliminated
//   together after one element), filling a block; the byte layout is in factor_format.hpp.
//
// Windowed solves (solve_window, docs/solvers.md "Windowed solves"): for W = [first, first + rows)
//   the substitutions of L_W D_W L_W^T x_W = b_W, L_W the principal submatrix of L on W's DOFs in
//   elimination order: every pivot outside W and every update reading or writing outside W skipped.
//   The window index, built by factorize alongside the records: per chunk a Chunk (its
//   RecordLocation and its first group, 16 bytes); per group (consecutive batches of one chunk,
//   closed once they hold >= 64 pivots, and at the chunk's end) a Group (byte offset, range
//   of pivot DOFs, range of referenced DOFs: 20 bytes) and two running bounds (max pivot DOF over
//   the groups up to it, min over the groups from it: 8 bytes). Total 28 bytes per group: at most
//   28/64 = 0.44 bytes per DOF, plus 16 + 28 bytes per chunk (its last, partial group); on the
//   paper's track 0.455 bytes per DOF with 64 KiB blocks, 0.439 with 1 MiB (window_index_bytes()).
//   The groups a window needs are found by binary search over the running bounds (elimination
//   follows the track, so they are consecutive); groups without a pivot in W are skipped unread,
//   groups whose referenced DOFs all lie in W go through the fast kernels, the others (W's edges)
//   through checked kernels. Chunks are read with RecordStore::read_at (out of core: the store's LRU
//   buffers keep the blocks of a sliding window, so each is read about once per passage).
//   Cost: O(|W| + 2 x 64 pivots) x front, O(log groups), and one or two record reads per pass.
//
// Storage modes: memory_budget == 0 keeps the records in memory; memory_budget > 0 writes them to a
// scratch file in scratch_location().path with at most min(memory_budget, the predicted factor's
// blocks) bytes of record buffers: the budget is a ceiling, a budget above the factor runs with the
// whole factor in buffers and allocates no more. Both modes run the same code on the same record
// bytes: results are bitwise identical.
// Memory: in-core, analyze uses 8 bytes per DOF once; out of core it works in windows of
// analysis_memory_bytes (one extra stream pass per window). Persistent state is the last-appearance
// bits (~1 byte per element), the window index (above), the front, one chunk buffer, and the
// store's buffers.
// Failures: NonPositivePivot names the DOF and the stream element after which it was eliminated;
// scratch::ScratchError comes from the store unchanged (the scratch file is removed); a stream whose
// structure (element sizes and DOFs, checked by a fingerprint) changes between analyze and factorize
// is a std::logic_error: call analyze() again for a new structure.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <vector>

#include "scratch/record_store.hpp"
#include "scratch/scratch_location.hpp"
#include "solver/linear/frontal/front_plan.hpp"
#include "solver/linear/frontal/last_appearance.hpp"
#include "solver/linear/frontal/substitution.hpp"
#include "solver/linear/frontal/window_index.hpp"
#include "solver/linear_solver.hpp"

namespace dati::solver {

namespace frontal {
class Factorizer;
}  // namespace frontal

struct FrontalOptions {
  /// Empty = the system temp directory, or /var/tmp when that is on tmpfs/ramfs (resolved by the
  /// constructor, see scratch_location()); a directory given here is checked when the store is
  /// created (a tmpfs/ramfs one is refused).
  std::filesystem::path scratch_dir;
  /// Ceiling on the bytes of record buffers (the store holds min(budget, predicted factor blocks));
  /// 0 = records in memory.
  std::uint64_t memory_budget = 0;
  std::size_t block_bytes = std::size_t{1} << 20;  ///< store block size (multiple of 4096)
  bool allow_tmpfs = false;  ///< passed to the store: scratch_dir taken as is even on tmpfs (tests)
  /// Out of core only: memory for analyze's last-appearance table (8 bytes per DOF of a window).
  std::uint64_t analysis_memory_bytes = std::uint64_t{16} << 20;
  scratch::FaultInjection faults;  ///< test hook, passed to the store; leave at its defaults
};

class FrontalSolver : public LinearSolver {
 public:
  /// Out of core (memory_budget > 0) without scratch_dir, resolves the scratch directory
  /// (scratch::resolve_scratch_directory): throws scratch::ScratchError when the system temp
  /// directory is on tmpfs/ramfs and /var/tmp is not a writable directory on a disk.
  explicit FrontalSolver(FrontalOptions options = {});
  ~FrontalSolver() override;
  FrontalSolver(const FrontalSolver&) = delete;
  FrontalSolver& operator=(const FrontalSolver&) = delete;

  /// Throws std::invalid_argument for a DOF outside [0, n) or repeated within an element,
  /// std::length_error for n >= 2^31 or a front wider than 65535.
  void analyze(const MatrixStream& matrix) override;
  /// Eliminates into the record store and seals it. The previous factor is dropped; its store is
  /// cleared and reused (memory, buffers and scratch file), so a refactorization faults no fresh
  /// pages. The store is created on the first call, pre-sized from analyze's planned records, and
  /// destroyed (its scratch file removed) when factorize fails.
  void factorize(const MatrixStream& matrix) override;
  /// rhs n x k row-major, overwritten by the solution. No allocation after the first call with k
  /// (beyond what the store's cursors do).
  void solve(Eigen::Ref<RhsMatrix> rhs) override;
  /// The windowed solve (LinearSolver::solve_window, "Windowed solves" above): reads only the
  /// records whose groups hold a pivot in W = [first, first + rhs.rows()); no allocation after the
  /// first call with this k. For W = [0, n) the same operations as solve(), in the same order
  /// (bitwise equal). Throws std::logic_error before factorize(), std::invalid_argument for a
  /// window outside [0, n); scratch::ScratchError from the store as solve() does.
  void solve_window(Eigen::Ref<RhsMatrix> rhs, DofIndex first) override;
  bool windowed_solves() const override { return true; }
  SolverStatistics statistics() const override;

  const FrontalOptions& options() const { return options_; }
  /// Records (chunks) and batches of the factor, known after analyze.
  std::uint64_t predicted_chunks() const { return plan_.records.chunks; }
  /// Out of core (memory_budget > 0): the predicted records and scratch bytes and the directory.
  FactorStorage factor_storage() const override;
  std::uint64_t predicted_batches() const { return plan_.records.batches; }
  /// Groups of the window index (see "Windowed solves"), known after factorize.
  std::uint64_t window_groups() const { return window_index_.group_count(); }
  /// Bytes of the window index held with the factor (chunk table, groups, running bounds).
  std::uint64_t window_index_bytes() const;
  /// The scratch file while a factor is held out of core; empty otherwise.
  std::filesystem::path scratch_path() const;
  /// Out of core: the directory of the scratch file and, when the system temp directory was on
  /// tmpfs/ramfs and /var/tmp is used instead, a one-line note for the user (scratch/ prints
  /// nothing). In core: empty path and note.
  const scratch::ScratchLocation& scratch_location() const { return scratch_location_; }
  /// Bytes of memory the record store holds for the factor (blocks or buffers); 0 before factorize.
  std::uint64_t store_memory_bytes() const;

 private:
  FrontalOptions options_;
  scratch::ScratchLocation scratch_location_;
  DofIndex n_ = 0;
  bool analyzed_ = false;
  bool factorized_ = false;
  frontal::LastAppearances last_;   ///< analyze: last-appearance bits (~1 byte per element), structure
  std::size_t chunk_capacity_ = 0;  ///< bytes of one record
  frontal::FrontPlan plan_;         ///< analyze: front width and the planned records
  SolverStatistics statistics_;
  std::unique_ptr<frontal::Factorizer> factorizer_;  ///< sized by analyze (the front, max_front^2)
  std::unique_ptr<scratch::RecordStore> store_;
  frontal::WindowIndex window_index_;  ///< built by factorize
  frontal::SolveWorkspace solve_workspace_;
};

}  // namespace dati::solver
