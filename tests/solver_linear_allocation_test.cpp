// The solve must not allocate after the first call with a given number of right-hand sides: a
// time-stepping run solves thousands of times. Counted by replacing the global operator new in this
// test executable (C++ allocations only; CHOLMOD allocates with malloc and is not counted here).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <new>

#include "solver/band_solver.hpp"
#include "solver/dense_reference.hpp"
#include "solver/frontal_solver.hpp"

#include "solver_allocation_counter.hpp"

namespace dati::solver {
namespace {

long allocations_during(const std::function<void()>& work) {
  const long before = g_allocations.load();
  work();
  return g_allocations.load() - before;
}

void expect_no_allocation_after_first_solve(LinearSolver& solver, const MatrixStream& stream) {
  solver.factorize(stream);
  for (const Eigen::Index k : {1, 5, 12}) {
    RhsMatrix x = RhsMatrix::Ones(stream.dof_count(), k);
    solver.solve(x);  // the first call with this k may size work buffers
    EXPECT_EQ(allocations_during([&] { solver.solve(x); }), 0) << "k = " << k;
  }
}

TEST(SolveAllocation, FrontalInCore) {
  const ElementListStream mesh = make_random_mesh_stream(2000, 8, 4);
  FrontalSolver solver;
  expect_no_allocation_after_first_solve(solver, mesh);
}

// Out of core the solve reads blocks back through the store's buffers, with read-ahead on its I/O
// thread: that path must not allocate either (the store builds its error messages only on failure).
// The budget of 4 blocks of 4 KiB against a factor of many blocks makes every solve read the file.
TEST(SolveAllocation, FrontalOutOfCore) {
  const ElementListStream mesh = make_random_mesh_stream(2000, 8, 4);
  const auto directory = std::filesystem::temp_directory_path();
  FrontalOptions options;
  options.scratch_dir = directory;
  options.block_bytes = 4096;
  options.memory_budget = 4 * 4096;
  FrontalSolver solver(options);
  expect_no_allocation_after_first_solve(solver, mesh);
  EXPECT_GT(solver.statistics().factor_bytes, 8u * 4096u);        // the factor outgrows the buffers
  EXPECT_GT(solver.statistics().scratch_bytes_read, 8u * 4096u);  // so the solves read the file
}

TEST(SolveAllocation, Band) {
  const ElementListStream chain = make_chain_stream(300, 4, 4);
  BandSolver solver;
  expect_no_allocation_after_first_solve(solver, chain);
}

}  // namespace
}  // namespace dati::solver
