// The frontal solver's two storage modes: records in memory, or out of core in a scratch file with a
// bounded buffer budget. Same arithmetic: bitwise identical results. Scratch files never outlive
// the solver, whether it succeeds or fails; they go to a disk (never a tmpfs system temp
// directory), and the budget is a ceiling (a budget above the factor allocates no more than it).
#include <gtest/gtest.h>
#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <new>
#include <optional>
#include <random>
#include <string>

#include "scratch/record_store.hpp"
#include "solver/dense_reference.hpp"
#include "solver/frontal_solver.hpp"
#include "testing_support.hpp"

// Heap bytes held by C++ allocations in this test executable, and their peak (reset by tests):
// the global allocation functions are replaced (new and delete both go to malloc/free; sizes from
// malloc_usable_size). The store's blocks come from mmap and are counted by store_memory_bytes().
namespace {
std::atomic<long long> g_heap_bytes{0};
std::atomic<long long> g_heap_peak{0};
void* counted_allocation(std::size_t bytes) {
  void* p = std::malloc(bytes == 0 ? 1 : bytes);
  if (p == nullptr) throw std::bad_alloc();
  const long long now = g_heap_bytes += static_cast<long long>(malloc_usable_size(p));
  long long peak = g_heap_peak.load();
  while (now > peak && !g_heap_peak.compare_exchange_weak(peak, now)) {
  }
  return p;
}
void counted_free(void* p) noexcept {
  if (p == nullptr) return;
  g_heap_bytes -= static_cast<long long>(malloc_usable_size(p));
  std::free(p);
}
}  // namespace
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t bytes) {
  return counted_allocation(bytes);
}
void* operator new[](std::size_t bytes) {
  return counted_allocation(bytes);
}
void operator delete(void* p) noexcept {
  counted_free(p);
}
void operator delete[](void* p) noexcept {
  counted_free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  counted_free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  counted_free(p);
}
#pragma GCC diagnostic pop

namespace dati::solver {
namespace {

namespace fs = std::filesystem;

using test_support::on_tmpfs;
using test_support::ScopedEnvironment;
using test_support::TempDir;

constexpr std::size_t kBlock = 4096;  // the smallest block: many blocks even for small factors

RhsMatrix random_rhs(DofIndex n, Eigen::Index k, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> value(-1.0, 1.0);
  RhsMatrix rhs(n, k);
  for (Eigen::Index i = 0; i < rhs.size(); ++i) rhs.data()[i] = value(random);
  return rhs;
}

bool bitwise_equal(const RhsMatrix& a, const RhsMatrix& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

FrontalOptions out_of_core(const fs::path& directory, std::uint64_t budget) {
  FrontalOptions options;
  options.scratch_dir = directory;
  options.block_bytes = kBlock;
  options.memory_budget = budget;
  return options;
}

/// Solves with an in-core and an out-of-core solver and expects bitwise identical solutions.
void expect_identical(const MatrixStream& stream, const FrontalOptions& options, const std::string& what) {
  SCOPED_TRACE(what);
  FrontalOptions in_memory;
  in_memory.block_bytes = options.block_bytes;
  FrontalSolver in_core(in_memory);
  FrontalSolver on_disk(options);
  in_core.factorize(stream);
  on_disk.factorize(stream);
  EXPECT_EQ(in_core.statistics().factor_bytes, on_disk.statistics().factor_bytes);
  EXPECT_GT(on_disk.statistics().factor_bytes, 4 * kBlock);  // the factor does not fit the buffers
  EXPECT_GE(on_disk.statistics().scratch_bytes_written, on_disk.statistics().factor_bytes);
  EXPECT_EQ(in_core.statistics().scratch_bytes_written, 0u);
  for (const Eigen::Index k : {1, 3, 5, 9}) {
    const RhsMatrix b = random_rhs(stream.dof_count(), k, static_cast<unsigned>(k));
    RhsMatrix x_core = b;
    RhsMatrix x_disk = b;
    in_core.solve(x_core);
    on_disk.solve(x_disk);
    EXPECT_TRUE(bitwise_equal(x_core, x_disk)) << "k = " << k;
    on_disk.solve(x_disk = b);  // a second pass over the file gives the same bits again
    EXPECT_TRUE(bitwise_equal(x_core, x_disk)) << "k = " << k << ", second solve";
  }
  EXPECT_GT(on_disk.statistics().scratch_bytes_read, 0u);
}

TEST(FrontalStorage, InCoreAndOutOfCoreAreBitwiseIdentical) {
  TempDir directory("dati-solver-test-identical");
  const ElementListStream mesh = make_random_mesh_stream(3000, 8, 17);
  const ElementListStream chain = make_chain_stream(1500, 4, 17);
  expect_identical(mesh, out_of_core(directory.path(), 4 * kBlock), "random mesh, 4 buffers");
  expect_identical(chain, out_of_core(directory.path(), 4 * kBlock), "chain, 4 buffers");
  EXPECT_EQ(directory.entries().size(), 0u);
}

// The substitution's kernels compiled for a batch shape (fronts up to 6 wide) and for k = 1..8
// columns do the general loop's operations in its order: each column of a 9-column solve (the
// run-time-k kernels, no shapes) has the bits of that column solved alone, with 3 columns or with 8,
// in core and out of core, on a chain (narrow fronts: every batch shaped) and a random mesh (fronts
// wider than 6 as well).
TEST(FrontalStorage, ShapedKernelsGiveTheBitsOfTheGeneralLoop) {
  TempDir directory("dati-solver-test-shapes");
  const ElementListStream chain = make_chain_stream(1500, 2, 11);
  const ElementListStream mesh = make_random_mesh_stream(2000, 8, 29);
  for (const ElementListStream* stream : {&chain, &mesh}) {
    for (const std::uint64_t budget : {std::uint64_t{0}, std::uint64_t{4 * kBlock}}) {
      FrontalOptions options = budget == 0 ? FrontalOptions{} : out_of_core(directory.path(), budget);
      options.block_bytes = kBlock;
      FrontalSolver solver(options);
      solver.factorize(*stream);
      const RhsMatrix b = random_rhs(stream->dof_count(), 9, 3);
      RhsMatrix all = b;
      solver.solve(all);
      for (const Eigen::Index k : {1, 3, 8}) {
        RhsMatrix some = b.leftCols(k);
        solver.solve(some);
        EXPECT_TRUE(bitwise_equal(some, all.leftCols(k))) << "k = " << k << ", budget " << budget;
      }
    }
  }
}

TEST(FrontalStorage, BudgetOfExactlyOneBlockWorks) {
  TempDir directory("dati-solver-test-one-block");
  const ElementListStream mesh = make_random_mesh_stream(2000, 8, 5);
  expect_identical(mesh, out_of_core(directory.path(), kBlock), "one block of buffers");
}

TEST(FrontalStorage, WindowedAnalysisGivesTheSameFactor) {
  // Out of core, analyze finds last appearances one window of DOFs per stream pass; a window of 100
  // DOFs (30 passes) must plan exactly the factor of a single pass.
  TempDir directory("dati-solver-test-windows");
  const ElementListStream mesh = make_random_mesh_stream(3000, 8, 23);
  FrontalOptions options = out_of_core(directory.path(), 8 * kBlock);
  options.analysis_memory_bytes = 800;
  FrontalSolver windowed(options);
  FrontalSolver single;
  windowed.factorize(mesh);
  single.factorize(mesh);
  EXPECT_EQ(windowed.statistics().predicted_factor_bytes, single.statistics().predicted_factor_bytes);
  EXPECT_EQ(windowed.statistics().factor_bytes, windowed.statistics().predicted_factor_bytes);
  const RhsMatrix b = random_rhs(mesh.dof_count(), 2, 3);
  RhsMatrix x_windowed = b;
  RhsMatrix x_single = b;
  windowed.solve(x_windowed);
  single.solve(x_single);
  EXPECT_TRUE(bitwise_equal(x_windowed, x_single));
}

TEST(FrontalStorage, BatchesLargerThanARecordAreSplit) {
  // One dense element over 120 DOFs: all 120 pivots are fully summed at once, a batch of ~58 KB,
  // far more than a 4 KiB block: the elimination is split into records, with the same arithmetic in
  // both modes, and the answer still matches the dense reference.
  const DofIndex n = 120;
  std::mt19937 random(3);
  std::uniform_real_distribution<double> entry(-1.0, 1.0);
  Eigen::MatrixXd g(n, n);
  for (Eigen::Index i = 0; i < g.size(); ++i) g.data()[i] = entry(random);
  Eigen::MatrixXd a = g * g.transpose() + static_cast<double>(n) * Eigen::MatrixXd::Identity(n, n);
  a = (0.5 * (a + a.transpose())).eval();
  std::vector<DofIndex> dofs(static_cast<std::size_t>(n));
  for (DofIndex i = 0; i < n; ++i) dofs[static_cast<std::size_t>(i)] = (i * 37) % n;  // a permutation
  Eigen::MatrixXd permuted(n, n);
  for (DofIndex i = 0; i < n; ++i) {
    for (DofIndex j = 0; j < n; ++j)
      permuted(i, j) = a(dofs[static_cast<std::size_t>(i)], dofs[static_cast<std::size_t>(j)]);
  }
  ElementListStream stream(n);
  stream.add(dofs, permuted);
  TempDir directory("dati-solver-test-split");
  FrontalOptions in_memory;
  in_memory.block_bytes = kBlock;
  FrontalSolver in_core(in_memory);
  FrontalSolver on_disk(out_of_core(directory.path(), 2 * kBlock));
  in_core.factorize(stream);
  on_disk.factorize(stream);
  EXPECT_GT(in_core.predicted_chunks(), 10u);
  EXPECT_EQ(in_core.statistics().max_front, n);
  const RhsMatrix b = random_rhs(n, 4, 8);
  RhsMatrix x_core = b;
  RhsMatrix x_disk = b;
  in_core.solve(x_core);
  on_disk.solve(x_disk);
  EXPECT_TRUE(bitwise_equal(x_core, x_disk));
  const Eigen::MatrixXd dense = assemble_dense(stream);
  const Eigen::MatrixXd reference = dense_ldlt_solve(dense, Eigen::MatrixXd(b));
  // cond(A) <~ (n + |G|^2) / n ~ 5 here: 1e-12 leaves a wide margin over eps-level round-off.
  EXPECT_LE((Eigen::MatrixXd(x_core) - reference).norm(), 1e-12 * reference.norm());
}

/// The same element structure with other values: every element matrix times `scale`, plus `shift`
/// on its diagonal (scale > 0, shift >= 0 keep an SPD stream SPD; scale < 0 makes it indefinite).
ElementListStream rescaled(const ElementListStream& stream, double scale, double shift) {
  ElementListStream copy(stream.dof_count());
  stream.for_each([&](const StreamElement& element) {
    const auto size = static_cast<std::size_t>(element.size);
    std::vector<DofIndex> dofs(element.dofs, element.dofs + size);
    std::vector<double> values(element.values, element.values + size * size);
    for (double& value : values) value *= scale;
    for (std::size_t i = 0; i < size; ++i) values[i + i * size] += shift;
    copy.add(dofs, values);
  });
  return copy;
}

TEST(FrontalStorage, RefactorizationReusesTheStoreAndMatchesAFreshSolver) {
  TempDir directory("dati-solver-test-refactorize");
  const ElementListStream first = make_random_mesh_stream(3000, 8, 23);
  const ElementListStream second = rescaled(first, 0.5, 3.0);
  for (const std::uint64_t budget : {std::uint64_t{0}, std::uint64_t{4 * kBlock}}) {
    SCOPED_TRACE(budget == 0 ? "in core" : "out of core, 4 buffers");
    FrontalOptions options = out_of_core(directory.path(), budget);
    FrontalSolver reused(options);
    reused.factorize(first);
    const fs::path path = reused.scratch_path();
    const SolverStatistics first_statistics = reused.statistics();
    for (const ElementListStream* stream : {&second, &first}) {
      reused.factorize(*stream);  // same structure, new values: the store is cleared and refilled
      EXPECT_EQ(reused.scratch_path(), path);
      EXPECT_EQ(directory.entries().size(), budget == 0 ? 0u : 1u);
      FrontalSolver fresh(options);
      fresh.factorize(*stream);
      EXPECT_EQ(reused.statistics().factor_bytes, fresh.statistics().factor_bytes);
      // Counts restart with each factor rather than accumulating over the reused store.
      EXPECT_EQ(reused.statistics().scratch_bytes_written, fresh.statistics().scratch_bytes_written);
      EXPECT_EQ(reused.statistics().scratch_bytes_written, first_statistics.scratch_bytes_written);
      for (const Eigen::Index k : {1, 3}) {
        const RhsMatrix b = random_rhs(stream->dof_count(), k, 40u + static_cast<unsigned>(k));
        RhsMatrix x_reused = b;
        RhsMatrix x_fresh = b;
        reused.solve(x_reused);
        fresh.solve(x_fresh);
        EXPECT_TRUE(bitwise_equal(x_reused, x_fresh)) << "k = " << k;
      }
    }
  }
  EXPECT_EQ(directory.entries().size(), 0u);
}

TEST(FrontalStorage, FailedRefactorizationDropsTheStoreAndTheNextOneStartsAfresh) {
  TempDir directory("dati-solver-test-refactorize-failure");
  const ElementListStream good = make_chain_stream(800, 4, 3);
  const ElementListStream indefinite = rescaled(good, -1.0, 0.0);  // same structure, -A
  FrontalSolver solver(out_of_core(directory.path(), 2 * kBlock));
  solver.factorize(good);
  EXPECT_EQ(directory.entries().size(), 1u);
  EXPECT_THROW(solver.factorize(indefinite), NonPositivePivot);
  EXPECT_TRUE(solver.scratch_path().empty());
  EXPECT_EQ(directory.entries().size(), 0u);  // the failed factor's file is gone at once
  RhsMatrix x = random_rhs(good.dof_count(), 1, 5);
  EXPECT_THROW(solver.solve(x), std::logic_error);  // no factor
  solver.factorize(good);
  FrontalSolver fresh(out_of_core(directory.path(), 2 * kBlock));
  fresh.factorize(good);
  RhsMatrix y = x;
  solver.solve(x);
  fresh.solve(y);
  EXPECT_TRUE(bitwise_equal(x, y));
}

TEST(FrontalStorage, ScratchFileLivesAsLongAsTheFactor) {
  TempDir directory("dati-solver-test-lifecycle");
  const ElementListStream chain = make_chain_stream(500, 4, 1);
  {
    FrontalSolver solver(out_of_core(directory.path(), 2 * kBlock));
    solver.factorize(chain);
    ASSERT_FALSE(solver.scratch_path().empty());
    EXPECT_TRUE(fs::exists(solver.scratch_path()));
    EXPECT_EQ(solver.scratch_path().parent_path(), directory.path());
    EXPECT_EQ(directory.entries().size(), 1u);
    solver.factorize(chain);  // a new factor replaces the old file
    EXPECT_EQ(directory.entries().size(), 1u);
  }
  EXPECT_EQ(directory.entries().size(), 0u);
}

TEST(FrontalStorage, UnwritableScratchDirectoryThrowsAndLeavesNoFile) {
  TempDir directory("dati-solver-test-unwritable");
  const ElementListStream chain = make_chain_stream(200, 4, 1);
  // A "directory" that is a regular file cannot hold files for anybody, root included.
  const fs::path not_a_directory = directory.path() / "plain-file";
  std::ofstream(not_a_directory) << "not a directory\n";
  std::vector<fs::path> unwritable{not_a_directory, directory.path() / "missing"};
  // A read-only directory stops everyone but root (who bypasses permissions; then it is skipped).
  const fs::path read_only = directory.path() / "read-only";
  fs::create_directory(read_only);
  fs::permissions(read_only, fs::perms::owner_read | fs::perms::owner_exec);
  if (::geteuid() != 0) unwritable.push_back(read_only);
  for (const fs::path& place : unwritable) {
    SCOPED_TRACE(place.string());
    FrontalSolver solver(out_of_core(place, 2 * kBlock));
    EXPECT_THROW(solver.factorize(chain), scratch::ScratchError);
    EXPECT_TRUE(solver.scratch_path().empty());
    RhsMatrix x(chain.dof_count(), 1);
    EXPECT_THROW(solver.solve(x), std::logic_error);  // no factor
  }
  // Nothing was created next to the plain file or in the read-only directory.
  EXPECT_EQ(directory.entries().size(), 2u);  // plain-file and read-only themselves
  EXPECT_EQ(std::distance(fs::directory_iterator(read_only), fs::directory_iterator{}), 0);
}

TEST(FrontalStorage, WriteFailureDuringFactorizeLeavesNoFile) {
  TempDir directory("dati-solver-test-write-failure");
  const ElementListStream chain = make_chain_stream(800, 4, 1);
  FrontalOptions options = out_of_core(directory.path(), 2 * kBlock);
  options.faults.fail_write_at_block = 3;
  options.faults.errno_value = ENOSPC;
  FrontalSolver solver(options);
  try {
    solver.factorize(chain);
    ADD_FAILURE() << "no ScratchError";
  } catch (const scratch::ScratchError& error) {
    EXPECT_EQ(error.error_number(), ENOSPC);
    EXPECT_NE(std::string(error.what()).find(directory.path().string()), std::string::npos) << error.what();
  }
  EXPECT_EQ(directory.entries().size(), 0u);
  RhsMatrix x(chain.dof_count(), 1);
  EXPECT_THROW(solver.solve(x), std::logic_error);
}

TEST(FrontalStorage, ReadFailureDuringSolveIsReported) {
  TempDir directory("dati-solver-test-read-failure");
  const ElementListStream chain = make_chain_stream(800, 4, 1);
  FrontalOptions options = out_of_core(directory.path(), 2 * kBlock);
  options.faults.fail_read_at_block = 2;
  {
    FrontalSolver solver(options);
    solver.factorize(chain);
    RhsMatrix x = random_rhs(chain.dof_count(), 1, 1);
    EXPECT_THROW(solver.solve(x), scratch::ScratchError);
  }
  EXPECT_EQ(directory.entries().size(), 0u);
}

TEST(FrontalStorage, NonPositivePivotOutOfCoreLeavesNoFile) {
  TempDir directory("dati-solver-test-pivot");
  ElementListStream chain = make_chain_stream(800, 4, 1);
  chain.add({3001}, Eigen::MatrixXd::Constant(1, 1, -1e3));
  FrontalSolver solver(out_of_core(directory.path(), 2 * kBlock));
  try {
    solver.factorize(chain);
    ADD_FAILURE() << "no NonPositivePivot";
  } catch (const NonPositivePivot& error) {
    EXPECT_EQ(error.dof(), 3001);
  }
  EXPECT_EQ(directory.entries().size(), 0u);
}

/// Peak heap bytes above the level at the start of `work`.
long long peak_heap_bytes_during(const std::function<void()>& work) {
  const long long start = g_heap_bytes.load();
  g_heap_peak.store(start);
  work();
  return g_heap_peak.load() - start;
}

TEST(FrontalStorage, BudgetAboveTheFactorAllocatesNoMoreThanTheFactorNeeds) {
  TempDir directory("dati-solver-test-huge-budget");
  const ElementListStream mesh = make_random_mesh_stream(3000, 8, 29);
  FrontalSolver probe(out_of_core(directory.path(), kBlock));
  probe.analyze(mesh);
  const std::uint64_t factor_blocks = probe.predicted_chunks();
  ASSERT_GT(factor_blocks, 4u);
  FrontalOptions in_memory;
  in_memory.block_bytes = kBlock;
  FrontalSolver in_core(in_memory);
  in_core.factorize(mesh);
  const RhsMatrix b = random_rhs(mesh.dof_count(), 3, 31);
  RhsMatrix x_core = b;
  in_core.solve(x_core);

  // The same run with a budget of exactly the factor, and with 99999999G (far above any memory).
  std::uint64_t memory_bytes[2] = {};
  long long peak[2] = {};
  const std::uint64_t budgets[2] = {factor_blocks * kBlock, std::uint64_t{99999999} << 30};
  for (int i = 0; i < 2; ++i) {
    SCOPED_TRACE(i == 0 ? "budget = the factor" : "budget = 99999999G");
    std::optional<FrontalSolver> solver;
    RhsMatrix x = b;
    peak[i] = peak_heap_bytes_during([&] {
      solver.emplace(out_of_core(directory.path(), budgets[i]));
      solver->factorize(mesh);
      solver->solve(x);
    });
    EXPECT_TRUE(bitwise_equal(x, x_core));
    memory_bytes[i] = solver->store_memory_bytes();
    EXPECT_EQ(memory_bytes[i], factor_blocks * kBlock);  // one buffer per block of the factor
    // The whole factor is held in buffers: written once, never read back, as in core.
    EXPECT_EQ(solver->statistics().scratch_bytes_written, factor_blocks * kBlock);
    EXPECT_EQ(solver->statistics().scratch_bytes_read, 0u);
  }
  EXPECT_EQ(memory_bytes[1], memory_bytes[0]);
  EXPECT_LE(peak[1], peak[0] + 4096) << "heap peak " << peak[1] << " vs " << peak[0] << " bytes";
  EXPECT_LT(peak[1], 16ll << 20);
  EXPECT_EQ(directory.entries().size(), 0u);
}

TEST(FrontalStorage, TmpfsSystemTempDirectoryGivesWayToVarTmpWithANote) {
  if (!on_tmpfs("/dev/shm")) GTEST_SKIP() << "/dev/shm is not a tmpfs here";
  if (on_tmpfs("/var/tmp") || ::access("/var/tmp", W_OK | X_OK) != 0)
    GTEST_SKIP() << "/var/tmp unusable here";
  const ElementListStream chain = make_chain_stream(500, 4, 1);
  ScopedEnvironment tmpdir("TMPDIR", "/dev/shm");
  FrontalSolver in_core{FrontalOptions{}};
  EXPECT_EQ(in_core.scratch_location().path, fs::path());
  EXPECT_EQ(in_core.scratch_location().note, "");  // nothing goes to a scratch file
  FrontalOptions options;
  options.block_bytes = kBlock;
  options.memory_budget = 2 * kBlock;
  fs::path scratch_file;
  {
    FrontalSolver solver(options);
    EXPECT_EQ(solver.scratch_location().path, fs::path("/var/tmp"));
    EXPECT_NE(solver.scratch_location().note.find("/dev/shm (TMPDIR) is a tmpfs"), std::string::npos)
        << solver.scratch_location().note;
    solver.factorize(chain);
    scratch_file = solver.scratch_path();
    EXPECT_EQ(scratch_file.parent_path(), fs::path("/var/tmp"));
    EXPECT_TRUE(fs::exists(scratch_file));
  }
  EXPECT_FALSE(fs::exists(scratch_file));
}

TEST(FrontalStorage, ExplicitTmpfsScratchDirectoryIsRefusedNamingTheFix) {
  if (!on_tmpfs("/dev/shm")) GTEST_SKIP() << "/dev/shm is not a tmpfs here";
  const ElementListStream chain = make_chain_stream(200, 4, 1);
  FrontalSolver solver(out_of_core("/dev/shm", 2 * kBlock));
  EXPECT_EQ(solver.scratch_location().path, fs::path("/dev/shm"));
  EXPECT_EQ(solver.scratch_location().note, "");
  try {
    solver.factorize(chain);
    FAIL() << "a tmpfs scratch directory was accepted";
  } catch (const scratch::ScratchError& error) {
    EXPECT_EQ(std::string(error.what()),
              "scratch: solver.scratch_dir = /dev/shm: a tmpfs (memory, not disk); choose a directory on a "
              "disk, or solver.memory_budget = 0 to keep the factor in memory");
  }
  EXPECT_TRUE(solver.scratch_path().empty());
}

}  // namespace
}  // namespace dati::solver
