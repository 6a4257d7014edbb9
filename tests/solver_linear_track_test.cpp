// The linear solvers on the paper's track (model::Track through TrackMatrixStream): static stiffness
// and Newmark's effective stiffness, against a dense Eigen reference and against each other.
#include <gtest/gtest.h>

#include <limits>
#include <memory>
#include <random>
#include <string>

#include <Eigen/Eigenvalues>

#include "model/track.hpp"
#include "solver/band_solver.hpp"
#include "solver/cholmod_solver.hpp"
#include "solver/dense_reference.hpp"
#include "solver/frontal_solver.hpp"
#include "solver/track_matrix.hpp"

namespace dati::solver {
namespace {

constexpr double kEpsilon = std::numeric_limits<double>::epsilon();

model::Config track_config(std::int64_t sleepers) {
  model::Config config;
  config.track.sleepers = sleepers;
  config.ballast.shear_stiffness = 78.4e6;  // the paper's shear coupling, so the stream has shear elements
  config.ballast.shear_damping = 80e3;
  config.rail.damping_ratio_1 = 0.02;
  config.rail.damping_ratio_2 = 0.02;
  return config;
}

struct NamedSolver {
  std::string name;
  std::unique_ptr<LinearSolver> solver;
};

std::vector<NamedSolver> all_solvers() {
  std::vector<NamedSolver> solvers;
  solvers.push_back({"band", std::make_unique<BandSolver>()});
  solvers.push_back({"cholmod", std::make_unique<CholmodSolver>()});
  solvers.push_back({"frontal", std::make_unique<FrontalSolver>()});
  return solvers;
}

RhsMatrix random_loads(DofIndex n, Eigen::Index k) {
  std::mt19937 random(42);
  std::uniform_real_distribution<double> value(-1e5, 1e5);  // N, N m
  RhsMatrix rhs(n, k);
  for (Eigen::Index i = 0; i < rhs.size(); ++i) rhs.data()[i] = value(random);
  return rhs;
}

/// Every solver against the dense reference (forward error scaled by the computed condition number:
/// |dx|/|x| <= 100 eps cond(A), at least 1e-12) and band vs CHOLMOD vs frontal to 1e-10 relative
/// (the design's agreement target; their differences are round-off of the same well-posed solve).
void expect_all_agree(const TrackMatrixStream& stream) {
  const Eigen::MatrixXd a = assemble_dense(stream);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(a, Eigen::EigenvaluesOnly);
  const double condition = eigen.eigenvalues().maxCoeff() / eigen.eigenvalues().minCoeff();
  ASSERT_GT(eigen.eigenvalues().minCoeff(), 0.0);
  const double tolerance = std::max(1e-12, 100.0 * kEpsilon * condition);
  const RhsMatrix b = random_loads(stream.dof_count(), 5);
  const Eigen::MatrixXd reference = dense_ldlt_solve(a, Eigen::MatrixXd(b));
  std::vector<Eigen::MatrixXd> solutions;
  for (auto& [name, solver] : all_solvers()) {
    SCOPED_TRACE(name + ", cond = " + std::to_string(condition));
    solver->factorize(stream);
    RhsMatrix x = b;
    solver->solve(x);
    EXPECT_LE((Eigen::MatrixXd(x) - reference).norm(), tolerance * reference.norm());
    solutions.emplace_back(x);
  }
  for (std::size_t s = 1; s < solutions.size(); ++s) {
    EXPECT_LE((solutions[s] - solutions[0]).norm(), 1e-10 * solutions[0].norm())
        << "solver " << s << " vs band";
  }
}

TEST(LinearSolversOnTrack, StaticStiffness) {
  const model::Track track(track_config(60));
  expect_all_agree(TrackMatrixStream(track, 1.0, 0.0, 0.0));
}

TEST(LinearSolversOnTrack, NewmarkEffectiveStiffness) {
  // Average acceleration (beta 1/4, gamma 1/2), dt = 1e-4 s: a0 = 1/(beta dt^2), a1 = gamma/(beta dt).
  const double dt = 1e-4;
  const model::Track track(track_config(60));
  expect_all_agree(TrackMatrixStream(track, 1.0, 0.5 / (0.25 * dt), 1.0 / (0.25 * dt * dt)));
}

TEST(LinearSolversOnTrack, StreamCombinesPrototypesOnce) {
  const model::Track track(track_config(12));
  const double k = 1.0, c = 2e4, m = 4e8;
  const TrackMatrixStream stream(track, k, c, m);
  EXPECT_EQ(stream.dof_count(), track.dofs().size());
  for (std::size_t id = 0; id < track.prototypes().size(); ++id) {
    const model::ElementMatrices& element = track.prototypes()[id];
    const double* combined = stream.combined(static_cast<std::int32_t>(id));
    for (int j = 0; j < element.size; ++j) {
      for (int i = 0; i < element.size; ++i) {
        // The same expression; 4 ulp (EXPECT_DOUBLE_EQ) allows a compiler contracting it to FMAs.
        EXPECT_DOUBLE_EQ(combined[i + j * element.size],
                         k * element.K(i, j) + c * element.C(i, j) + m * element.M(i, j));
      }
    }
  }
  std::int64_t elements = 0;
  stream.for_each([&](const StreamElement& element) {
    EXPECT_EQ(element.ordinal, elements);
    ++elements;
  });
  EXPECT_EQ(elements, track.element_count());
}

TEST(LinearSolversOnTrack, FrontStaysACrossSectionWide) {
  // The front and the factor bytes per DOF do not grow with the track's length.
  const model::Track short_track(track_config(20));
  const model::Track long_track(track_config(400));
  FrontalSolver short_solver;
  FrontalSolver long_solver;
  short_solver.analyze(TrackMatrixStream(short_track, 1.0, 0.0, 0.0));
  long_solver.analyze(TrackMatrixStream(long_track, 1.0, 0.0, 0.0));
  const SolverStatistics s = short_solver.statistics();
  const SolverStatistics l = long_solver.statistics();
  EXPECT_EQ(s.max_front, l.max_front);
  EXPECT_LE(l.max_front, 8);
  const double short_per_dof = static_cast<double>(s.predicted_factor_bytes) / static_cast<double>(s.dofs);
  const double long_per_dof = static_cast<double>(l.predicted_factor_bytes) / static_cast<double>(l.dofs);
  EXPECT_NEAR(long_per_dof, short_per_dof, 0.1 * short_per_dof);  // only the ends differ
}

TEST(LinearSolversOnTrack, NonPositivePivotNamesTheTrackDof) {
  // K - 1e12 M is far from positive definite: each solver stops at its first non-positive pivot and
  // names that DOF in the track's words.
  const model::Track track(track_config(10));
  const TrackMatrixStream stream(track, 1.0, 0.0, -1e12);
  for (auto& [name, solver] : all_solvers()) {
    SCOPED_TRACE(name);
    try {
      solver->factorize(stream);
      ADD_FAILURE() << "no NonPositivePivot";
    } catch (const NonPositivePivot& error) {
      const std::string message = error.what();
      const std::string described = stream.describe_dof(error.dof());
      EXPECT_NE(message.find("(" + described + ")"), std::string::npos) << message;
      EXPECT_TRUE(described.find("rail node") == 0 || described.find("sleeper") == 0 ||
                  described.find("ballast") == 0)
          << described;
      EXPECT_LT(error.pivot(), 0.0);
    }
  }
}

}  // namespace
}  // namespace dati::solver
