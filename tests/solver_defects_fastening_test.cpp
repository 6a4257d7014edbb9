// A missing (or damaged) fastening in a static run: `[defect.N] type = fastening` with
// stiffness_factor = damping_factor = 0 removes the pad at one sleeper; the rail over it deflects more
// and the neighbouring sleepers take the load. Reference: the intact track's own solves and the
// Sherman-Morrison formula for the rank-one change of K, an exact identity independent of the defect
// code path (the modified track is assembled by model/track_defects, the reference never sees it).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "solver/dynamic_system.hpp"
#include "solver/track_matrix.hpp"
#include "solver_dynamic_testing.hpp"

namespace dati::solver {
namespace {

using testing::RecordingSink;

constexpr std::int64_t kDefectSleeper = 20;
constexpr double kLoad = 100e3;  // N

/// The paper's track (docs/input.md defaults), 41 sleepers, one 100 kN moving-force wheel standing over
/// sleeper 20 (static analysis: the load at its start position).
model::Config one_load_over_sleeper(double pad_factor) {
  model::Config config;
  config.analysis.type = model::AnalysisType::Static;
  config.track.sleepers = 41;
  config.vehicle.model = model::VehicleModel::MovingForce;
  config.vehicle.wheel_loads = {kLoad};
  config.vehicle.wheel_offsets = {0.0};
  config.vehicle.start_position = static_cast<double>(kDefectSleeper) * config.track.sleeper_spacing;
  config.time.duration = 0.01;  // the static run ignores it; train_motion checks the wheel stays on
  if (pad_factor != 1.0) {
    model::TrackDefectParams fastening;
    fastening.name = "defect.1";
    fastening.type = model::TrackDefectType::Fastening;
    fastening.sleeper = kDefectSleeper;
    fastening.stiffness_factor = pad_factor;
    fastening.damping_factor = pad_factor;
    config.defects.push_back(fastening);
  }
  return config;
}

/// The static run's rail deflection at every rail node (m).
std::vector<double> static_rail(const model::Config& config) {
  const model::Track track(config);
  BandSolver band;
  RecordingSink sink;
  run_static_analysis(config, track, band, sink);
  return sink.static_field_.rail;
}

/// Sherman-Morrison on the intact track: removing the fraction (1 - factor) of the pad spring K_p at
/// sleeper i changes K by -(1 - factor) K_p d d^T, d = e_rail - e_sleeper, so
///   u' = u + K^-1 d (dK d^T u) / (1 - dK d^T K^-1 d),   dK = (1 - factor) K_p.
std::vector<double> sherman_morrison_rail(double pad_factor) {
  const model::Config config = one_load_over_sleeper(1.0);
  const model::Track track(config);
  const model::DofMap& dofs = track.dofs();
  const TrackMatrixStream k_matrix(track, 1.0, 0.0, 0.0);
  BandSolver band;
  band.analyze(k_matrix);
  band.factorize(k_matrix);
  RhsMatrix rhs = RhsMatrix::Zero(dofs.size(), 2);
  // The same load vector as the static run: the wheel's load spread over its contact patch.
  const model::RailPatch p =
      track.rail_patch(static_cast<double>(kDefectSleeper) * config.track.sleeper_spacing,
                       model::contact_patch_half_length(config, track));
  for (int k = 0; k < p.terms; ++k)
    rhs(p.dofs[static_cast<std::size_t>(k)], 0) += p.weights[static_cast<std::size_t>(k)] * kLoad;
  const DofIndex rail = dofs.rail_deflection(dofs.rail_node_of_sleeper(kDefectSleeper));
  const DofIndex sleeper = dofs.sleeper(kDefectSleeper);
  rhs(rail, 1) = 1.0;
  rhs(sleeper, 1) = -1.0;
  band.solve(rhs);
  const double dk = (1.0 - pad_factor) * config.pad.stiffness;
  const double d_u = rhs(rail, 0) - rhs(sleeper, 0);
  const double d_g = rhs(rail, 1) - rhs(sleeper, 1);
  const double scale = dk * d_u / (1.0 - dk * d_g);
  std::vector<double> result;
  for (std::int64_t node = 0; node < dofs.rail_nodes(); ++node) {
    const DofIndex dof = dofs.rail_deflection(node);
    result.push_back(rhs(dof, 0) + scale * rhs(dof, 1));
  }
  return result;
}

TEST(FasteningDefect, MissingFasteningRaisesTheRailDeflectionThere) {
  const std::vector<double> intact = static_rail(one_load_over_sleeper(1.0));
  const model::Track track(one_load_over_sleeper(1.0));
  const auto node = static_cast<std::size_t>(track.dofs().rail_node_of_sleeper(kDefectSleeper));
  const auto bay_nodes = static_cast<std::size_t>(track.dofs().elements_per_bay());
  for (const double factor : {0.5, 0.0}) {
    const std::vector<double> damaged = static_rail(one_load_over_sleeper(factor));
    const std::vector<double> reference = sherman_morrison_rail(factor);
    ASSERT_EQ(damaged.size(), reference.size());
    // Two independent routes to the same linear solution of a well-conditioned SPD system (band LDL^T,
    // condition ~1e7 for this track): 1e-9 relative to the deflection under the load.
    double worst = 0.0;
    for (std::size_t i = 0; i < damaged.size(); ++i)
      worst = std::max(worst, std::abs(damaged[i] - reference[i]));
    EXPECT_LT(worst, 1e-9 * damaged[node]) << "factor " << factor;
    std::printf(
        "[ info ] pad x %.1f at sleeper %lld: rail under the load %.4f mm (intact %.4f mm, %+.1f %%); "
        "Sherman-Morrison differs by %.2e m\n",
        factor, static_cast<long long>(kDefectSleeper), 1e3 * damaged[node], 1e3 * intact[node],
        100.0 * (damaged[node] / intact[node] - 1.0), worst);
    EXPECT_GT(damaged[node], intact[node]);
    // The rail over the neighbouring sleepers goes down more too: they carry what the pad no longer does.
    EXPECT_GT(damaged[node - bay_nodes], intact[node - bay_nodes]);
    EXPECT_GT(damaged[node + bay_nodes], intact[node + bay_nodes]);
  }
}

TEST(FasteningDefect, NeighbouringPadsCarryTheLoadOfAMissingOne) {
  // Pad forces from the static deflection (static_track_deflection: the full state vector).
  const auto pad_forces = [](const model::Config& config) {
    const model::Track track(config);
    BandSolver band;
    const double x[1] = {static_cast<double>(kDefectSleeper) * config.track.sleeper_spacing};
    const double loads[1] = {kLoad};
    const std::vector<double> u = static_track_deflection(track, band, x, loads);
    std::vector<double> forces;
    for (std::int64_t i = 0; i < track.dofs().sleepers(); ++i)
      forces.push_back(track.pad_force(i, u.data(), nullptr));
    return forces;
  };
  const std::vector<double> intact = pad_forces(one_load_over_sleeper(1.0));
  const std::vector<double> missing = pad_forces(one_load_over_sleeper(0.0));
  const auto i = static_cast<std::size_t>(kDefectSleeper);
  EXPECT_EQ(missing[i], 0.0);  // no pad, no force: exactly (K_p = 0, C_p = 0)
  EXPECT_GT(missing[i - 1], intact[i - 1]);
  EXPECT_GT(missing[i + 1], intact[i + 1]);
  // Statics: the pads together carry the load either way (semi-infinite ends carry a little: the
  // paper's track has them; < 1e-3 of the load beyond +-20 sleepers, so 1e-3 is the bound).
  double sum_intact = 0.0, sum_missing = 0.0;
  for (std::size_t k = 0; k < intact.size(); ++k) {
    sum_intact += intact[k];
    sum_missing += missing[k];
  }
  EXPECT_NEAR(sum_intact / kLoad, 1.0, 1e-3);
  EXPECT_NEAR(sum_missing / kLoad, 1.0, 1e-3);
  std::printf(
      "[ info ] pad forces at sleepers 19 / 20 / 21: intact %.1f / %.1f / %.1f kN, fastening missing "
      "%.1f / %.1f / %.1f kN\n",
      intact[i - 1] / 1e3, intact[i] / 1e3, intact[i + 1] / 1e3, missing[i - 1] / 1e3, missing[i] / 1e3,
      missing[i + 1] / 1e3);
}

}  // namespace
}  // namespace dati::solver
