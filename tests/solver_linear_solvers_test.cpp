// The three linear solvers (variable band, CHOLMOD, frontal) against a dense Eigen LDL^T reference
// and against each other: track-like chains, random element meshes whose front grows and shrinks,
// several right-hand sides at once, non-positive pivots, edge cases.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <random>
#include <string>

#include <Eigen/Eigenvalues>

#include "solver/band_solver.hpp"
#include "solver/cholmod_solver.hpp"
#include "solver/dense_reference.hpp"
#include "solver/frontal_solver.hpp"

namespace dati::solver {
namespace {

constexpr double kEpsilon = std::numeric_limits<double>::epsilon();

struct NamedSolver {
  std::string name;
  std::unique_ptr<LinearSolver> solver;
};

std::vector<NamedSolver> all_solvers() {
  std::vector<NamedSolver> solvers;
  solvers.push_back({"band", std::make_unique<BandSolver>()});
  solvers.push_back({"cholmod natural", std::make_unique<CholmodSolver>()});
  solvers.push_back(
      {"cholmod amd", std::make_unique<CholmodSolver>(CholmodOptions{CholmodOptions::Ordering::Amd})});
  solvers.push_back({"frontal", std::make_unique<FrontalSolver>()});
  return solvers;
}

RhsMatrix random_rhs(DofIndex n, Eigen::Index k, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> value(-1.0, 1.0);
  RhsMatrix rhs(n, k);
  for (Eigen::Index i = 0; i < rhs.size(); ++i) rhs.data()[i] = value(random);
  return rhs;
}

double condition_number(const Eigen::MatrixXd& a) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(a, Eigen::EigenvaluesOnly);
  return eigen.eigenvalues().maxCoeff() / eigen.eigenvalues().minCoeff();
}

// Forward error of an LDL^T solve: |dx|/|x| <~ c n eps cond(A). For the matrices below the
// condition number is computed, and the tolerance is 1e-12 unless 100 eps cond(A) is larger
// (then the tolerance follows the condition number, and the test says so in its output).
double forward_tolerance(double condition) {
  return std::max(1e-12, 100.0 * kEpsilon * condition);
}

// Backward error (residual) of Cholesky without pivoting on an SPD matrix of front/bandwidth w:
// |A x - b| <= ~ (w + 1) eps |A| |x| (no growth for SPD). w <= 40 here; 1e-13 is ~20x that bound,
// independent of the conditioning.
constexpr double kResidualTolerance = 1e-13;

void expect_solves_like_dense(const ElementListStream& stream, const std::string& what) {
  const Eigen::MatrixXd a = assemble_dense(stream);
  const double condition = condition_number(a);
  const double tolerance = forward_tolerance(condition);
  const RhsMatrix b = random_rhs(stream.dof_count(), 3, 7);
  const Eigen::MatrixXd reference = dense_ldlt_solve(a, Eigen::MatrixXd(b));
  for (auto& [name, solver] : all_solvers()) {
    SCOPED_TRACE(what + ", " + name + ", cond = " + std::to_string(condition));
    solver->analyze(stream);
    solver->factorize(stream);
    RhsMatrix x = b;
    solver->solve(x);
    const double forward = (Eigen::MatrixXd(x) - reference).norm() / reference.norm();
    EXPECT_LE(forward, tolerance);
    const double residual =
        (a * Eigen::MatrixXd(x) - Eigen::MatrixXd(b)).norm() / (a.norm() * Eigen::MatrixXd(x).norm());
    EXPECT_LE(residual, kResidualTolerance);
  }
}

TEST(LinearSolvers, TrackLikeChainsMatchDenseReference) {
  for (int section = 2; section <= 6; ++section) {
    const ElementListStream chain = make_chain_stream(60, section, 11u + static_cast<unsigned>(section));
    expect_solves_like_dense(chain, "chain of 60 cells x " + std::to_string(section) + " DOFs");
  }
}

TEST(LinearSolvers, RandomMeshesMatchDenseReference) {
  for (unsigned seed = 1; seed <= 8; ++seed) {
    const ElementListStream mesh = make_random_mesh_stream(300, 8, seed);
    expect_solves_like_dense(mesh, "random mesh seed " + std::to_string(seed));
  }
}

TEST(LinearSolvers, RandomMeshFrontGrowsAndShrinks) {
  // The test meshes must exercise a varying front: max_front well above its typical width, and the
  // frontal factor exactly as large as analyze predicted.
  const ElementListStream mesh = make_random_mesh_stream(2000, 8, 3);
  FrontalSolver frontal;
  frontal.factorize(mesh);
  const SolverStatistics stats = frontal.statistics();
  EXPECT_GE(stats.max_front, 20);
  EXPECT_EQ(stats.factor_bytes, stats.predicted_factor_bytes);
  EXPECT_GT(frontal.predicted_batches(), 100u);
}

TEST(LinearSolvers, SeveralRightHandSidesEqualColumnByColumn) {
  const ElementListStream mesh = make_random_mesh_stream(400, 6, 21);
  for (const Eigen::Index k : {2, 5, 8, 11}) {  // 11: the run-time-k kernels of the frontal solver
    const RhsMatrix b = random_rhs(mesh.dof_count(), k, 5);
    for (auto& [name, solver] : all_solvers()) {
      SCOPED_TRACE(name + ", k = " + std::to_string(k));
      solver->factorize(mesh);
      RhsMatrix together = b;
      solver->solve(together);
      for (Eigen::Index c = 0; c < k; ++c) {
        RhsMatrix column = b.col(c);
        solver->solve(column);
        if (name == "band" || name == "frontal") {
          // Same operations in the same order for every column, whatever k: bitwise equal.
          EXPECT_EQ(0, std::memcmp(column.data(), Eigen::VectorXd(together.col(c)).data(),
                                   sizeof(double) * static_cast<std::size_t>(column.size())));
        } else {
          // CHOLMOD's own kernels may order a k-column solve differently: round-off, 1e-13
          // relative is ~500 eps for this well-conditioned mesh.
          EXPECT_LE((Eigen::VectorXd(column) - Eigen::VectorXd(together.col(c))).norm(),
                    1e-13 * Eigen::VectorXd(column).norm());
        }
      }
    }
  }
}

TEST(LinearSolvers, SolveAcceptsAStridedBlock) {
  // Eigen::Ref may view a block of a wider matrix: the row stride is not k.
  const ElementListStream chain = make_chain_stream(30, 4, 2);
  const RhsMatrix wide = random_rhs(chain.dof_count(), 5, 3);
  for (auto& [name, solver] : all_solvers()) {
    SCOPED_TRACE(name);
    solver->factorize(chain);
    RhsMatrix block_solved = wide;
    solver->solve(block_solved.middleCols(1, 2));
    RhsMatrix alone = wide.middleCols(1, 2);
    solver->solve(alone);
    EXPECT_LE((Eigen::MatrixXd(block_solved.middleCols(1, 2)) - Eigen::MatrixXd(alone)).norm(),
              1e-14 * Eigen::MatrixXd(alone).norm());  // same solve, round-off at most
    EXPECT_EQ(Eigen::MatrixXd(block_solved.col(0)), Eigen::MatrixXd(wide.col(0)));  // untouched
    EXPECT_EQ(Eigen::MatrixXd(block_solved.col(4)), Eigen::MatrixXd(wide.col(4)));
  }
}

TEST(LinearSolvers, RefactorizeAndReanalyze) {
  // factorize again with new values (same structure) replaces the factor; a new structure needs a
  // new analyze.
  const ElementListStream mesh = make_random_mesh_stream(200, 5, 9);
  const ElementListStream chain = make_chain_stream(50, 4, 9);          // also 200 DOFs
  const ElementListStream chain_values = make_chain_stream(50, 4, 10);  // same structure, new values
  for (auto& [name, solver] : all_solvers()) {
    SCOPED_TRACE(name);
    solver->factorize(mesh);
    solver->analyze(chain);
    solver->factorize(chain);
    solver->factorize(chain_values);
    RhsMatrix x = random_rhs(chain.dof_count(), 1, 1);
    const Eigen::MatrixXd b = x;
    solver->solve(x);
    const Eigen::MatrixXd a = assemble_dense(chain_values);
    EXPECT_LE((a * Eigen::MatrixXd(x) - b).norm() / (a.norm() * Eigen::MatrixXd(x).norm()),
              kResidualTolerance);
  }
}

TEST(LinearSolvers, FrontalRejectsAStructureChangedSinceAnalyze) {
  const ElementListStream mesh = make_random_mesh_stream(200, 5, 9);
  const ElementListStream chain = make_chain_stream(50, 4, 9);  // same DOF count, other structure
  FrontalSolver frontal;
  frontal.analyze(mesh);
  EXPECT_THROW(frontal.factorize(chain), std::logic_error);
  RhsMatrix x(200, 1);
  EXPECT_THROW(frontal.solve(x), std::logic_error);  // no factor
}

/// A chain whose DOF `bad` gets a large negative diagonal element: every elimination order meets a
/// negative pivot first at `bad` (the rest is SPD; eliminating others first only adds negative
/// Schur terms to it).
ElementListStream chain_with_negative_dof(DofIndex bad) {
  ElementListStream chain = make_chain_stream(20, 4, 4);
  chain.add({bad}, Eigen::MatrixXd::Constant(1, 1, -1e3));
  return chain;
}

TEST(LinearSolvers, NonPositivePivotNamesTheDof) {
  const DofIndex bad = 17;  // cell 4, dof 1 of the chain
  const ElementListStream chain = chain_with_negative_dof(bad);
  for (auto& [name, solver] : all_solvers()) {
    SCOPED_TRACE(name);
    try {
      solver->factorize(chain);
      ADD_FAILURE() << "no NonPositivePivot";
    } catch (const NonPositivePivot& error) {
      EXPECT_EQ(error.dof(), bad);
      EXPECT_LT(error.pivot(), -900.0);  // -1e3 plus the SPD part's O(1) diagonal
      const std::string message = error.what();
      EXPECT_NE(message.find("non-positive pivot"), std::string::npos) << message;
      EXPECT_NE(message.find("at DOF 17 (cell 4 dof 1)"), std::string::npos) << message;
      if (name == "frontal") {
        EXPECT_GE(error.element(), 0);
        EXPECT_NE(message.find("eliminated after stream element " + std::to_string(error.element())),
                  std::string::npos)
            << message;
      }
    }
  }
}

TEST(LinearSolvers, NonPositivePivotValuesAgree) {
  // With a natural elimination order the band and CHOLMOD pivots are the same number; the frontal
  // solver eliminates in its own order, so only the sign is common.
  const ElementListStream chain = chain_with_negative_dof(17);
  BandSolver band;
  CholmodSolver cholmod;
  double band_pivot = 0.0;
  double cholmod_pivot = 0.0;
  try {
    band.factorize(chain);
  } catch (const NonPositivePivot& error) {
    band_pivot = error.pivot();
  }
  try {
    cholmod.factorize(chain);
  } catch (const NonPositivePivot& error) {
    cholmod_pivot = error.pivot();
  }
  ASSERT_LT(band_pivot, 0.0);
  // Same quantity, different summation orders: a few eps of |pivot|.
  EXPECT_NEAR(cholmod_pivot, band_pivot, 1e-12 * std::abs(band_pivot));
}

TEST(LinearSolvers, NonFinitePivotIsReported) {
  ElementListStream chain = make_chain_stream(10, 3, 4);
  chain.add({5}, Eigen::MatrixXd::Constant(1, 1, std::numeric_limits<double>::quiet_NaN()));
  for (auto& [name, solver] : all_solvers()) {
    SCOPED_TRACE(name);
    EXPECT_THROW(solver->factorize(chain), NonPositivePivot);
  }
}

TEST(LinearSolvers, DofInNoElementIsAZeroPivot) {
  ElementListStream stream(3);
  stream.add({0, 2}, std::vector<double>{2.0, -1.0, -1.0, 2.0});  // DOF 1 appears nowhere
  for (auto& [name, solver] : all_solvers()) {
    SCOPED_TRACE(name);
    try {
      solver->factorize(stream);
      ADD_FAILURE() << "no NonPositivePivot";
    } catch (const NonPositivePivot& error) {
      EXPECT_EQ(error.dof(), 1);
      EXPECT_EQ(error.pivot(), 0.0);
    }
  }
}

TEST(LinearSolvers, InvalidDofIsRejected) {
  ElementListStream stream(2);
  stream.add({0, 2}, std::vector<double>{2.0, -1.0, -1.0, 2.0});
  for (auto& [name, solver] : all_solvers()) {
    SCOPED_TRACE(name);
    EXPECT_THROW(solver->analyze(stream), std::invalid_argument);
  }
}

TEST(LinearSolvers, OneDof) {
  ElementListStream stream(1);
  stream.add({0}, std::vector<double>{4.0});
  stream.add({0}, std::vector<double>{0.5});
  for (auto& [name, solver] : all_solvers()) {
    SCOPED_TRACE(name);
    solver->factorize(stream);
    RhsMatrix x(1, 3);
    x << 9.0, -4.5, 1.0;
    solver->solve(x);
    // x = b / 4.5: one division (or multiplication by the rounded inverse): within 1 ulp.
    EXPECT_NEAR(x(0, 0), 2.0, 2.0 * kEpsilon * 2.0);
    EXPECT_NEAR(x(0, 1), -1.0, 2.0 * kEpsilon);
    EXPECT_NEAR(x(0, 2), 1.0 / 4.5, 2.0 * kEpsilon);
  }
}

TEST(LinearSolvers, NoDofs) {
  const ElementListStream empty(0);
  for (auto& [name, solver] : all_solvers()) {
    SCOPED_TRACE(name);
    solver->factorize(empty);
    RhsMatrix x(0, 2);
    EXPECT_NO_THROW(solver->solve(x));
    EXPECT_EQ(solver->statistics().dofs, 0);
  }
}

TEST(LinearSolvers, ZeroRightHandSides) {
  const ElementListStream chain = make_chain_stream(5, 3, 1);
  for (auto& [name, solver] : all_solvers()) {
    SCOPED_TRACE(name);
    solver->factorize(chain);
    RhsMatrix none(chain.dof_count(), 0);
    EXPECT_NO_THROW(solver->solve(none));
    EXPECT_EQ(solver->statistics().solves, 1);
    RhsMatrix wrong(chain.dof_count() + 1, 1);
    EXPECT_THROW(solver->solve(wrong), std::invalid_argument);
  }
}

TEST(LinearSolvers, SolveBeforeFactorizeIsALogicError) {
  for (auto& [name, solver] : all_solvers()) {
    SCOPED_TRACE(name);
    RhsMatrix x(3, 1);
    EXPECT_THROW(solver->solve(x), std::logic_error);
  }
}

TEST(LinearSolvers, FactoryMakesTheRequestedSolver) {
  const ElementListStream chain = make_chain_stream(5, 3, 1);
  for (const auto& [type, name] :
       {std::pair{model::SolverType::Frontal, "frontal"}, std::pair{model::SolverType::Band, "band"},
        std::pair{model::SolverType::Cholmod, "cholmod"}}) {
    model::SolverParams params;
    params.type = type;
    const auto solver = make_linear_solver(params);
    solver->analyze(chain);
    EXPECT_EQ(solver->statistics().name, name);
    EXPECT_EQ(solver->statistics().dofs, chain.dof_count());
  }
  EXPECT_EQ(model::SolverParams{}.type, model::SolverType::Frontal);  // the default
}

TEST(LinearSolvers, StatisticsDescribeTheFactor) {
  // A chain of 4-DOF sections: band columns reach back at most 5 rows (the beam element couples
  // w_i .. theta_{i+1}), so the skyline height is at most 6 with the diagonal.
  const ElementListStream chain = make_chain_stream(40, 4, 3);
  BandSolver band;
  band.factorize(chain);
  EXPECT_EQ(band.statistics().max_front, 6);
  FrontalSolver frontal;
  frontal.factorize(chain);
  const SolverStatistics stats = frontal.statistics();
  EXPECT_EQ(stats.factor_bytes, stats.predicted_factor_bytes);
  EXPECT_GT(stats.max_front, 0);
  EXPECT_LE(stats.max_front, 8);               // a cross-section wide, however long the chain
  EXPECT_EQ(stats.scratch_bytes_written, 0u);  // in memory
  // The dense front stores fewer values than the band's profile for this stream order.
  EXPECT_LT(stats.factor_bytes, band.statistics().factor_bytes);
}

}  // namespace
}  // namespace dati::solver
