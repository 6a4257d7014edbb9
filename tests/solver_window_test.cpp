// Windowed solves (LinearSolver::solve_window; docs/solvers.md "Windowed solves") of the
// frontal and band solvers: the window [0, n) is the full solve bit for bit; a window solves
// L_W D_W L_W^T x_W = b_W with L_W the factor's principal submatrix on W in the solver's
// elimination order (checked against a dense reference built from that definition); on the paper's
// track the windowed response to a unit load equals the full solve; out of core, a window sliding
// along the track reads each factor block about once and never the far end's records.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <initializer_list>
#include <limits>
#include <memory>
#include <new>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "model/track.hpp"
#include "solver/band_solver.hpp"
#include "solver/dense_reference.hpp"
#include "solver/frontal_solver.hpp"
#include "solver/newmark.hpp"
#include "solver/track_matrix.hpp"

#include "solver_allocation_counter.hpp"

namespace dati::solver {
namespace {

constexpr double kEpsilon = std::numeric_limits<double>::epsilon();
constexpr std::size_t kSmallBlock = 64 * 1024;  // bytes: many records on a short track

/// The paper's track (model::Config defaults, 2 rail elements per bay).
model::Config paper_track(std::int64_t sleepers) {
  model::Config config;
  config.track.sleepers = sleepers;
  config.track.elements_per_bay = 2;
  return config;
}

/// Newmark average acceleration's effective stiffness K + a0 M + a1 C at dt = 1e-4 s.
TrackMatrixStream effective_stiffness(const model::Track& track) {
  const Newmark newmark = Newmark::average_acceleration(1e-4);
  return TrackMatrixStream(track, 1.0, newmark.a1(), newmark.a0());
}

FrontalOptions out_of_core(std::uint64_t blocks, std::size_t block_bytes = kSmallBlock) {
  FrontalOptions options;
  options.scratch_dir = std::filesystem::temp_directory_path();
  options.allow_tmpfs = true;  // the test's temp directory may be a tmpfs
  options.block_bytes = block_bytes;
  options.memory_budget = blocks * block_bytes;
  return options;
}

RhsMatrix random_rhs(DofIndex rows, Eigen::Index k, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> value(-1.0, 1.0);
  RhsMatrix rhs(rows, k);
  for (Eigen::Index i = 0; i < rhs.size(); ++i) rhs.data()[i] = value(random);
  return rhs;
}

bool bitwise_equal(const RhsMatrix& a, const RhsMatrix& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return false;
  return std::equal(a.data(), a.data() + a.size(), b.data(),
                    [](double x, double y) { return std::memcmp(&x, &y, sizeof x) == 0; });
}

// ---------------------------------------------------------------------------------------------
// The window [0, n) is solve(), bit for bit (the same operations in the same order).

void expect_full_window_is_solve(LinearSolver& solver, const MatrixStream& stream) {
  solver.factorize(stream);
  const DofIndex n = stream.dof_count();
  for (const Eigen::Index k : {1, 4, 9}) {
    SCOPED_TRACE("k = " + std::to_string(k));
    const RhsMatrix b = random_rhs(n, k, static_cast<unsigned>(k));
    RhsMatrix full = b;
    solver.solve(full);
    RhsMatrix window = b;
    solver.solve_window(window, 0);
    EXPECT_TRUE(bitwise_equal(full, window));
  }
}

TEST(SolveWindow, FullWindowIsTheFullSolveBitwise) {
  const model::Track track(paper_track(300));
  const TrackMatrixStream stream = effective_stiffness(track);
  {
    SCOPED_TRACE("band");
    BandSolver band;
    expect_full_window_is_solve(band, stream);
  }
  {
    SCOPED_TRACE("frontal in core");
    FrontalOptions options;
    options.block_bytes = kSmallBlock;
    FrontalSolver frontal(options);
    expect_full_window_is_solve(frontal, stream);
  }
  {
    SCOPED_TRACE("frontal out of core");
    FrontalSolver frontal(out_of_core(3, 4096));
    expect_full_window_is_solve(frontal, stream);
    EXPECT_GT(frontal.predicted_chunks(), 3u);  // more records than buffers: blocks are re-read
  }
}

TEST(SolveWindow, InCoreAndOutOfCoreWindowsAreBitwiseIdentical) {
  const model::Track track(paper_track(300));
  const TrackMatrixStream stream = effective_stiffness(track);
  FrontalOptions in_core;
  in_core.block_bytes = kSmallBlock;
  FrontalSolver memory(in_core);
  FrontalSolver disk(out_of_core(2));
  memory.factorize(stream);
  disk.factorize(stream);
  const DofIndex n = stream.dof_count();
  for (const DofIndex first : {DofIndex{0}, DofIndex{777}, n / 2, n - 500}) {
    for (const Eigen::Index k : {1, 4, 9}) {
      RhsMatrix a = random_rhs(500, k, static_cast<unsigned>(first + k));
      RhsMatrix b = a;
      memory.solve_window(a, first);
      disk.solve_window(b, first);
      EXPECT_TRUE(bitwise_equal(a, b)) << "window at " << first << ", k = " << k;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// The definition: x_W = (L_W D_W L_W^T)^-1 b_W, L_W the principal submatrix on W of the unit lower
// factor in the solver's elimination order.

/// The elimination order of the frontal solver (frontal_solver.hpp): after each stream element, the
/// DOFs whose last appearance it is, in the element's DOF order.
std::vector<DofIndex> frontal_order(const MatrixStream& stream) {
  std::vector<std::int64_t> last(static_cast<std::size_t>(stream.dof_count()), -1);
  std::int64_t ordinal = 0;
  stream.for_each([&](const StreamElement& element) {
    for (int p = 0; p < element.size; ++p) last[static_cast<std::size_t>(element.dofs[p])] = ordinal;
    ++ordinal;
  });
  std::vector<DofIndex> order;
  ordinal = 0;
  stream.for_each([&](const StreamElement& element) {
    for (int p = 0; p < element.size; ++p) {
      if (last[static_cast<std::size_t>(element.dofs[p])] == ordinal) order.push_back(element.dofs[p]);
    }
    ++ordinal;
  });
  return order;
}

/// Dense LDL^T without pivoting of A (SPD): unit lower L and the pivots d.
void dense_ldlt(const Eigen::MatrixXd& a, Eigen::MatrixXd& l, Eigen::VectorXd& d) {
  const Eigen::Index n = a.rows();
  l = Eigen::MatrixXd::Identity(n, n);
  d.resize(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    double pivot = a(j, j);
    for (Eigen::Index r = 0; r < j; ++r) pivot -= l(j, r) * l(j, r) * d(r);
    d(j) = pivot;
    for (Eigen::Index i = j + 1; i < n; ++i) {
      double sum = a(i, j);
      for (Eigen::Index r = 0; r < j; ++r) sum -= l(i, r) * l(j, r) * d(r);
      l(i, j) = sum / pivot;
    }
  }
}

/// The factor of A in a given elimination order (position -> DOF), dense.
struct DenseFactor {
  std::vector<DofIndex> order;
  Eigen::MatrixXd l;  ///< unit lower, rows/columns = positions in `order`
  Eigen::VectorXd d;
};

DenseFactor dense_factor(const Eigen::MatrixXd& a, std::vector<DofIndex> order) {
  const Eigen::Index n = a.rows();
  Eigen::MatrixXd permuted(n, n);  // P A P^T: row/column p is DOF order[p]
  for (Eigen::Index p = 0; p < n; ++p) {
    for (Eigen::Index q = 0; q < n; ++q) {
      permuted(p, q) = a(order[static_cast<std::size_t>(p)], order[static_cast<std::size_t>(q)]);
    }
  }
  DenseFactor factor;
  factor.order = std::move(order);
  dense_ldlt(permuted, factor.l, factor.d);
  return factor;
}

/// The reference windowed solve from the definition: W's DOFs keep their relative elimination order
/// in L_W. Returns x_W (rows = DOFs first .. first + b.rows() - 1) and the condition number of
/// L_W D_W L_W^T in `condition`.
Eigen::MatrixXd reference_window(const DenseFactor& factor, DofIndex first, const Eigen::MatrixXd& b,
                                 double& condition) {
  const auto& order = factor.order;
  std::vector<Eigen::Index> positions;  // positions (in elimination order) of W's DOFs
  for (std::size_t p = 0; p < order.size(); ++p) {
    if (order[p] >= first && order[p] < first + b.rows()) positions.push_back(static_cast<Eigen::Index>(p));
  }
  const auto w = static_cast<Eigen::Index>(positions.size());
  Eigen::MatrixXd l_w(w, w);
  Eigen::VectorXd d_w(w);
  Eigen::MatrixXd b_w(w, b.cols());
  for (Eigen::Index i = 0; i < w; ++i) {
    for (Eigen::Index j = 0; j < w; ++j) l_w(i, j) = factor.l(positions[i], positions[j]);
    d_w(i) = factor.d(positions[i]);
    b_w.row(i) = b.row(order[static_cast<std::size_t>(positions[i])] - first);
  }
  const Eigen::MatrixXd m_w = l_w * d_w.asDiagonal() * l_w.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(m_w, Eigen::EigenvaluesOnly);
  condition = eigen.eigenvalues().maxCoeff() / eigen.eigenvalues().minCoeff();
  const Eigen::MatrixXd y = l_w.triangularView<Eigen::UnitLower>().solve(b_w);
  const Eigen::MatrixXd z = d_w.cwiseInverse().asDiagonal() * y;
  const Eigen::MatrixXd x_w = l_w.transpose().triangularView<Eigen::UnitUpper>().solve(z);
  Eigen::MatrixXd x(b.rows(), b.cols());
  for (Eigen::Index i = 0; i < w; ++i)
    x.row(order[static_cast<std::size_t>(positions[i])] - first) = x_w.row(i);
  return x;
}

/// solve_window on windows of every kind (ends, middle, one DOF, random cuts through records and
/// batches) against the reference. Tolerance: both sides are backward-stable substitutions with
/// the same factor entries up to the round-off of two factorizations (dense here, frontal/band
/// there); the forward error is bounded by a modest multiple of eps cond(L_W D_W L_W^T) (the
/// condition number computed per window), floored at 1e-13.
void expect_windows_match_definition(LinearSolver& solver, const MatrixStream& stream,
                                     const std::vector<DofIndex>& order) {
  solver.factorize(stream);
  const DenseFactor factor = dense_factor(assemble_dense(stream), order);
  const DofIndex n = stream.dof_count();
  std::vector<std::pair<DofIndex, DofIndex>> windows = {
      {0, n}, {0, 40}, {n - 37, 37}, {n / 2, 1}, {5, n - 9}};
  std::mt19937 random(7);
  for (int w = 0; w < 20; ++w) {
    const DofIndex size = std::uniform_int_distribution<DofIndex>(1, n / 3)(random);
    windows.emplace_back(std::uniform_int_distribution<DofIndex>(0, n - size)(random), size);
  }
  for (const auto& [first, size] : windows) {
    for (const Eigen::Index k : {1, 4, 9}) {
      SCOPED_TRACE("window [" + std::to_string(first) + ", " + std::to_string(first + size) +
                   "), k = " + std::to_string(k));
      RhsMatrix x = random_rhs(size, k, static_cast<unsigned>(first * 31 + size + k));
      double condition = 0.0;
      const Eigen::MatrixXd reference = reference_window(factor, first, Eigen::MatrixXd(x), condition);
      solver.solve_window(x, first);
      const double tolerance = std::max(1e-13, 100.0 * kEpsilon * condition);
      EXPECT_LE((Eigen::MatrixXd(x) - reference).norm(), tolerance * reference.norm())
          << "cond = " << condition;
    }
  }
}

std::vector<DofIndex> natural_order(DofIndex n) {
  std::vector<DofIndex> order(static_cast<std::size_t>(n));
  for (DofIndex i = 0; i < n; ++i) order[static_cast<std::size_t>(i)] = i;
  return order;
}

TEST(SolveWindow, BandSolvesThePrincipalSubmatrixOfItsFactor) {
  const ElementListStream chain = make_chain_stream(60, 4, 11);  // 240 DOFs
  BandSolver band;
  expect_windows_match_definition(band, chain, natural_order(chain.dof_count()));
  const model::Track track(paper_track(20));
  const TrackMatrixStream stream = effective_stiffness(track);
  expect_windows_match_definition(band, stream, natural_order(stream.dof_count()));
}

TEST(SolveWindow, FrontalSolvesThePrincipalSubmatrixOfItsFactorInItsOrder) {
  // 4 KiB blocks: the windows cut through records, groups and batches.
  FrontalOptions small;
  small.block_bytes = 4096;
  for (const bool disk : {false, true}) {
    SCOPED_TRACE(disk ? "out of core" : "in core");
    FrontalOptions options = disk ? out_of_core(2, 4096) : small;
    {
      const ElementListStream chain = make_chain_stream(60, 4, 11);
      FrontalSolver frontal(options);
      expect_windows_match_definition(frontal, chain, frontal_order(chain));
      EXPECT_GE(frontal.predicted_chunks(), 4u);  // windows cut through records
    }
    {
      // Scattered DOFs, a front that grows and shrinks: elimination far from DOF order.
      const ElementListStream mesh = make_random_mesh_stream(220, 5, 3);
      FrontalSolver frontal(options);
      expect_windows_match_definition(frontal, mesh, frontal_order(mesh));
    }
    {
      const model::Track track(paper_track(20));
      const TrackMatrixStream stream = effective_stiffness(track);
      FrontalSolver frontal(options);
      expect_windows_match_definition(frontal, stream, frontal_order(stream));
    }
  }
}

// ---------------------------------------------------------------------------------------------
// The use case: the response of the effective stiffness to a unit load in the middle of a track
// of 2000 sleepers, on a window of +-300 DOFs around the load, equals the full solve. The response
// (a column of the inverse) decays with distance; measured here for K + a0 M + a1 C at dt = 1e-4 s
// (6 DOFs per 0.55 m bay), relative to its peak: 1e-3 at 6 DOFs, 1e-7 at 12, 6e-10 at 24,
// 1e-13 at 36, 3e-17 at 48, 2e-32 at 100, 7e-94 at 300 DOFs (a factor ~1e-2 per sleeper). The
// window's error is of the order of the response at its edges (measured: 3e-5 for +-12 DOFs,
// 7e-9 for +-24, 2e-12 for +-36, 4e-16 for +-48): +-300 DOFs is exact to round-off, +-48 DOFs
// (4.4 m) is within the 1e-12 tolerance, and +-12 DOFs is not (the window does truncate).

void expect_window_reproduces_unit_response(LinearSolver& solver, const model::Track& track,
                                            const TrackMatrixStream& stream) {
  solver.factorize(stream);
  const DofIndex n = stream.dof_count();
  const DofIndex load =
      track.dofs().rail_deflection(track.dofs().rail_node_of_sleeper(track.middle_sleeper()));
  for (const Eigen::Index k : {1, 4}) {
    RhsMatrix full = RhsMatrix::Zero(n, k);
    for (Eigen::Index c = 0; c < k; ++c) full(load, c) = 1.0 + static_cast<double>(c);  // N
    solver.solve(full);
    const double peak = full.cwiseAbs().maxCoeff();
    const auto window_error = [&](DofIndex reach) {
      RhsMatrix window = RhsMatrix::Zero(2 * reach + 1, k);
      for (Eigen::Index c = 0; c < k; ++c) window(reach, c) = 1.0 + static_cast<double>(c);
      solver.solve_window(window, load - reach);
      return (Eigen::MatrixXd(window) - Eigen::MatrixXd(full.middleRows(load - reach, 2 * reach + 1)))
          .cwiseAbs()
          .maxCoeff();
    };
    SCOPED_TRACE("k = " + std::to_string(k) + ", peak " + std::to_string(peak) + " m");
    EXPECT_LE(window_error(300), 1e-12 * peak);
    EXPECT_LE(window_error(48), 1e-12 * peak);
    EXPECT_GT(window_error(12), 1e-8 * peak);
    // The full solution outside the +-300 window, which the window leaves out, is below tolerance.
    const double outside = std::max(full.topRows(load - 300).cwiseAbs().maxCoeff(),
                                    full.bottomRows(n - (load + 301)).cwiseAbs().maxCoeff());
    EXPECT_LE(outside, 1e-12 * peak);
  }
}

TEST(SolveWindow, UnitLoadOnTheTrackNeedsOnlyTheWindow) {
  const model::Track track(paper_track(2000));
  const TrackMatrixStream stream = effective_stiffness(track);
  {
    SCOPED_TRACE("band");
    BandSolver band;
    expect_window_reproduces_unit_response(band, track, stream);
  }
  {
    SCOPED_TRACE("frontal");
    FrontalSolver frontal;
    expect_window_reproduces_unit_response(frontal, track, stream);
  }
}

// ---------------------------------------------------------------------------------------------
// Out of core: a window sliding from one end of the track to the other under a budget of a few
// blocks reads each block about once; windows at one end never read the other end's records.

TEST(SolveWindow, SlidingWindowReadsEachBlockAboutOnce) {
  const model::Track track(paper_track(2000));
  const TrackMatrixStream stream = effective_stiffness(track);
  FrontalSolver frontal(out_of_core(4));
  frontal.factorize(stream);
  const DofIndex n = stream.dof_count();
  const DofIndex size = 600;
  const DofIndex step = 5;
  RhsMatrix window(size, 1);
  std::int64_t solves = 0;
  for (DofIndex first = 0; first + size <= n; first += step) {
    window.setZero();
    window(size / 2, 0) = 1.0;
    frontal.solve_window(window, first);
    ++solves;
  }
  const SolverStatistics figures = frontal.statistics();
  EXPECT_GT(solves, 2000);
  EXPECT_EQ(figures.window_solves, solves);
  EXPECT_EQ(figures.lowest_dof_solved, 0);
  EXPECT_EQ(figures.highest_dof_solved, (n - size) / step * step + size - 1);
  // Each block once (the LRU keeps the 2 or 3 blocks a window spans); 1.2: the blocks' unused tails
  // (a record fills its block to within one batch) and slack for a re-read at a boundary.
  EXPECT_LE(static_cast<double>(figures.scratch_bytes_read), 1.2 * static_cast<double>(figures.factor_bytes));
  EXPECT_GE(figures.scratch_bytes_read, figures.factor_bytes);  // every block was needed
  // A window spans at most two records: at most two reads per pass.
  EXPECT_LE(figures.factor_records_read, 4u * static_cast<std::uint64_t>(solves));
  // The window index's memory (frontal_solver.hpp): 28 bytes per group of >= 64 pivots, plus one
  // partial group and a 16-byte entry per record: under half a byte per DOF.
  const double index_bound =
      28.0 * static_cast<double>(n) / 64.0 + 44.0 * static_cast<double>(frontal.predicted_chunks());
  EXPECT_LE(static_cast<double>(frontal.window_index_bytes()), index_bound);
  EXPECT_LE(frontal.window_index_bytes(), static_cast<std::uint64_t>(n) / 2);
}

TEST(SolveWindow, WindowsAtOneEndNeverReadTheOtherEnd) {
  const model::Track track(paper_track(2000));
  const TrackMatrixStream stream = effective_stiffness(track);
  // A budget that holds the whole factor: bytes read = distinct blocks read.
  FrontalSolver frontal(out_of_core(1000));
  frontal.factorize(stream);
  const DofIndex n = stream.dof_count();
  const auto chunks = static_cast<double>(frontal.predicted_chunks());
  const DofIndex span = n / 10;  // the windows stay in the first (last) tenth of the DOFs
  // Records are filled in elimination order, which follows the DOFs along the track: the span's
  // share of the records, plus one partial record at each end of it.
  const double allowed_records = chunks * static_cast<double>(span) / static_cast<double>(n) + 2.0;
  for (const bool left : {true, false}) {
    SCOPED_TRACE(left ? "left end" : "right end");
    frontal.factorize(stream);  // resets the window figures
    RhsMatrix window(300, 4);
    for (DofIndex first = left ? 0 : n - span; first + 300 <= (left ? span : n); first += 50) {
      window.setOnes();
      frontal.solve_window(window, first);
    }
    const SolverStatistics figures = frontal.statistics();
    EXPECT_EQ(figures.lowest_dof_solved, left ? 0 : n - span);
    EXPECT_LT(figures.highest_dof_solved, left ? span : n);
    const double blocks_read =
        static_cast<double>(figures.scratch_bytes_read) / static_cast<double>(frontal.options().block_bytes);
    EXPECT_LE(blocks_read, allowed_records);
    EXPECT_GT(figures.factor_records_read, 0u);
  }
}

// ---------------------------------------------------------------------------------------------
// No allocation after the first windowed solve with a given k (a time-stepping run solves
// thousands of windows), for windows anywhere on the track, in core and out of core.

TEST(SolveWindow, NoAllocationAfterTheFirstCallWithAGivenK) {
  const model::Track track(paper_track(300));
  const TrackMatrixStream stream = effective_stiffness(track);
  FrontalOptions in_core;
  in_core.block_bytes = 4096;
  std::vector<std::unique_ptr<LinearSolver>> solvers;
  solvers.push_back(std::make_unique<BandSolver>());
  solvers.push_back(std::make_unique<FrontalSolver>(in_core));
  solvers.push_back(std::make_unique<FrontalSolver>(out_of_core(2, 4096)));
  const DofIndex n = stream.dof_count();
  for (auto& solver : solvers) {
    solver->factorize(stream);
    for (const Eigen::Index k : {1, 4, 12}) {
      RhsMatrix x = RhsMatrix::Ones(300, k);
      solver->solve_window(x, 0);  // the first call with this k may size work buffers
      const long before = g_allocations.load();
      for (DofIndex first = 0; first + 300 <= n; first += 97) {
        x.setOnes();
        solver->solve_window(x, first);
      }
      EXPECT_EQ(g_allocations.load() - before, 0) << "k = " << k;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Timing (docs/solvers.md "Windowed solves"), skipped unless DATI_WINDOW_TIMING_DOFS lists track
// sizes, e.g. DATI_WINDOW_TIMING_DOFS=1e5,1e6: per size and solver, the full solve against 2000
// windowed solves of |W| = 600 DOFs sliding by 10 DOFs, k = 1 and 4 (best of 5 full solves; the
// mean over 2000 windows, best of 3 passes over different stretches of the track; MiB read: the
// scratch bytes the 3 passes read out of core, each new block once). The windowed solve must be at least 10x
// faster than the full one (it does ~|W| / n of the work) and agree with it (1e-12 of the peak, as above).

double seconds_of(const std::function<void()>& work) {
  const auto start = std::chrono::steady_clock::now();
  work();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

TEST(SolveWindow, TimingOnLongTracks) {
  const char* sizes = std::getenv("DATI_WINDOW_TIMING_DOFS");
  if (sizes == nullptr) GTEST_SKIP() << "set DATI_WINDOW_TIMING_DOFS=1e5,1e6 to measure";
  std::vector<double> dof_counts;
  for (std::string rest = sizes; !rest.empty();) {
    const std::size_t comma = rest.find(',');
    dof_counts.push_back(std::stod(rest.substr(0, comma)));
    rest = comma == std::string::npos ? "" : rest.substr(comma + 1);
  }
  std::printf(
      "| n | solver | k | full solve (ms) | windowed |W|=600 (us) | ratio | records read/solve | MiB read in "
      "the pass |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (const double dofs : dof_counts) {
    const model::Track track(paper_track(static_cast<std::int64_t>(dofs / 6.0)));  // 6 DOFs per bay
    const TrackMatrixStream stream = effective_stiffness(track);
    const DofIndex n = stream.dof_count();
    for (const std::string name : {"frontal", "frontal-ooc", "band"}) {
      std::unique_ptr<LinearSolver> solver;
      if (name == "band") {
        solver = std::make_unique<BandSolver>();
      } else if (name == "frontal") {
        solver = std::make_unique<FrontalSolver>();
      } else {
        solver = std::make_unique<FrontalSolver>(out_of_core(4, std::size_t{1} << 20));  // 4 MiB of buffers
      }
      solver->factorize(stream);
      for (const Eigen::Index k : {1, 4}) {
        RhsMatrix full = RhsMatrix::Zero(n, k);
        std::vector<double> full_times;
        for (int repeat = 0; repeat < 5; ++repeat) {
          full.setZero();
          full(n / 2, 0) = 1.0;
          full_times.push_back(seconds_of([&] { solver->solve(full); }));
        }
        std::sort(full_times.begin(), full_times.end());
        const DofIndex size = 600;
        const int windows = 2000;
        RhsMatrix window(size, k);
        const auto slide = [&](DofIndex start, int count, double* error) {
          for (int w = 0; w < count; ++w) {
            const DofIndex first =
                start + 10 * w;  // the load at the window's centre, 10 DOFs further each time
            window.setZero();
            window(size / 2, 0) = 1.0;
            solver->solve_window(window, first);
            if (error != nullptr && w == count - 1) {
              full.setZero();
              full(first + size / 2, 0) = 1.0;
              solver->solve(full);
              *error = (Eigen::MatrixXd(window.col(0)) - Eigen::MatrixXd(full.col(0).segment(first, size)))
                           .cwiseAbs()
                           .maxCoeff() /
                       full.col(0).cwiseAbs().maxCoeff();
            }
          }
        };
        slide(n / 8, 200, nullptr);  // warm-up elsewhere on the track
        const std::uint64_t records_before = solver->statistics().factor_records_read;
        const std::uint64_t bytes_before = solver->statistics().scratch_bytes_read;
        double windowed = std::numeric_limits<double>::infinity();  // best of 3 passes over fresh stretches
        for (int pass = 0; pass < 3; ++pass) {
          const DofIndex start = n / 4 + pass * (10 * windows + size);
          windowed = std::min(windowed, seconds_of([&] { slide(start, windows, nullptr); }));
        }
        const double mib_read =
            static_cast<double>(solver->statistics().scratch_bytes_read - bytes_before) / (1024.0 * 1024.0);
        const double records =
            static_cast<double>(solver->statistics().factor_records_read - records_before) / (3 * windows);
        const double per_window = windowed / windows;
        double error = 0.0;
        slide(n / 2, 1, &error);
        std::printf("| %.0e | %s | %ld | %.2f | %.1f | %.0f | %.2f | %.0f |\n", static_cast<double>(n),
                    name.c_str(), static_cast<long>(k), 1e3 * full_times[0], 1e6 * per_window,
                    full_times[0] / per_window, records, mib_read);
        EXPECT_LE(error, 1e-12) << name;
        EXPECT_LE(10.0 * per_window, full_times[0]) << name << ", k = " << k;
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Statistics: the union of the windows, a full solve as [0, n), records read, reset by factorize.

TEST(SolveWindow, StatisticsFollowTheWindowsAndRestartAtFactorize) {
  const model::Track track(paper_track(300));
  const TrackMatrixStream stream = effective_stiffness(track);
  const DofIndex n = stream.dof_count();
  FrontalOptions options;
  options.block_bytes = 4096;
  FrontalSolver frontal(options);
  BandSolver band;
  for (LinearSolver* solver : std::initializer_list<LinearSolver*>{&frontal, &band}) {
    const bool is_frontal = solver == &frontal;
    SCOPED_TRACE(is_frontal ? "frontal" : "band");
    solver->factorize(stream);
    SolverStatistics figures = solver->statistics();
    EXPECT_EQ(figures.window_solves, 0);
    EXPECT_EQ(figures.lowest_dof_solved, -1);
    EXPECT_EQ(figures.highest_dof_solved, -1);
    RhsMatrix window = RhsMatrix::Ones(100, 2);
    solver->solve_window(window, 500);
    solver->solve_window(window, 900);
    figures = solver->statistics();
    EXPECT_EQ(figures.window_solves, 2);
    EXPECT_EQ(figures.lowest_dof_solved, 500);
    EXPECT_EQ(figures.highest_dof_solved, 999);
    const std::uint64_t window_records = figures.factor_records_read;
    EXPECT_EQ(window_records > 0, is_frontal);
    RhsMatrix full = RhsMatrix::Ones(n, 2);
    solver->solve(full);
    figures = solver->statistics();
    EXPECT_EQ(figures.window_solves, 2);      // solve() is not a windowed solve ...
    EXPECT_EQ(figures.lowest_dof_solved, 0);  // ... but counts as the window [0, n)
    EXPECT_EQ(figures.highest_dof_solved, n - 1);
    // A full solve reads every record twice (forward and backward pass).
    EXPECT_EQ(figures.factor_records_read - window_records, is_frontal ? 2 * frontal.predicted_chunks() : 0u);
    solver->factorize(stream);
    figures = solver->statistics();
    EXPECT_EQ(figures.window_solves, 0);
    EXPECT_EQ(figures.lowest_dof_solved, -1);
    EXPECT_EQ(figures.factor_records_read, 0u);
  }
}

// ---------------------------------------------------------------------------------------------
// Errors.

TEST(SolveWindow, ErrorsAreTheDocumentedExceptions) {
  const ElementListStream chain = make_chain_stream(20, 3, 5);
  const DofIndex n = chain.dof_count();
  std::vector<std::unique_ptr<LinearSolver>> solvers;
  solvers.push_back(std::make_unique<BandSolver>());
  solvers.push_back(std::make_unique<FrontalSolver>());
  for (auto& solver : solvers) {
    SCOPED_TRACE(dynamic_cast<BandSolver*>(solver.get()) != nullptr ? "band" : "frontal");
    EXPECT_TRUE(solver->windowed_solves());
    RhsMatrix rhs = RhsMatrix::Ones(10, 2);
    try {  // before factorize: a logic error, not a bad argument
      solver->solve_window(rhs, 0);
      ADD_FAILURE() << "no exception before factorize";
    } catch (const std::invalid_argument& error) {
      ADD_FAILURE() << "invalid_argument instead of logic_error: " << error.what();
    } catch (const std::logic_error&) {
    }
    solver->factorize(chain);
    EXPECT_THROW(solver->solve_window(rhs, -1), std::invalid_argument);
    EXPECT_THROW(solver->solve_window(rhs, n - 9), std::invalid_argument);
    try {
      solver->solve_window(rhs, n);
      ADD_FAILURE() << "no exception for a window past the end";
    } catch (const std::invalid_argument& error) {
      EXPECT_NE(std::string(error.what()).find("[" + std::to_string(n) + ", " + std::to_string(n + 10) + ")"),
                std::string::npos)
          << error.what();
    }
    EXPECT_NO_THROW(solver->solve_window(rhs, n - 10));  // the last 10 DOFs
    RhsMatrix empty(0, 2);
    EXPECT_NO_THROW(solver->solve_window(empty, n));  // an empty window is allowed anywhere in [0, n]
  }
}

}  // namespace
}  // namespace dati::solver
