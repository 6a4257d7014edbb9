// The track half of the dynamic step: the compact M and C operators, exact energy conservation of the
// undamped track in free vibration, a moving constant load against the Winkler beam's steady state,
// and the absence of the element-passing artefact.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <random>

#include "model/input_rules.hpp"
#include "model/train.hpp"
#include "solver/band_solver.hpp"
#include "solver/dynamic_analysis.hpp"
#include "solver/dynamic_system.hpp"
#include "solver/dynamics/active_window.hpp"
#include "solver/dynamics/envelopes.hpp"
#include "solver/newmark.hpp"
#include "solver/sparse_ops.hpp"
#include "solver_dynamic_testing.hpp"

namespace dati::solver {
namespace {

using testing::RecordingSink;

// The compact operators hold exactly the dense assembly (same sums in a different order: round-off
// of a few additions, relative 1e-15), and their products match dense ones to 1e-14 relative.
TEST(SymmetricSparse, MatchesTheDenseAssembly) {
  model::Config config = testing::compact_config(12);
  config.track.elements_per_bay = 3;
  config.ballast.shear_stiffness = 3e7;
  config.ballast.shear_damping = 1e4;
  config.rail.damping_ratio_1 = 0.02;
  config.rail.damping_ratio_2 = 0.05;
  const model::Track track(config);
  const MatrixCoefficients coefficients[3] = {{0, 0, 1}, {0, 1, 0}, {1, 0, 0}};
  const SymmetricSparse sparse = SymmetricSparse::from_track(track, coefficients);
  const Eigen::MatrixXd dense[3] = {testing::dense_track_matrix(track, 0, 0, 1),
                                    testing::dense_track_matrix(track, 0, 1, 0),
                                    testing::dense_track_matrix(track, 1, 0, 0)};
  const auto n = static_cast<Eigen::Index>(track.dofs().size());
  for (int m = 0; m < 3; ++m) {
    const double scale = dense[m].cwiseAbs().maxCoeff();
    for (Eigen::Index i = 0; i < n; ++i) {
      for (Eigen::Index j = 0; j < n; ++j) EXPECT_NEAR(sparse.entry(m, i, j), dense[m](i, j), 1e-15 * scale);
    }
  }
  std::mt19937 random(3);
  std::uniform_real_distribution<double> uniform(-1, 1);
  Eigen::VectorXd x[3];
  for (auto& v : x) v = Eigen::VectorXd::NullaryExpr(n, [&] { return uniform(random); });
  const double* pointers[3] = {x[0].data(), x[1].data(), x[2].data()};
  // Strided output into a row-major matrix column, as the time step does.
  RhsMatrix out = RhsMatrix::Constant(n, 3, 7.0);
  sparse.multiply(pointers, out.data() + 1, 3);
  const Eigen::VectorXd expected = dense[0] * x[0] + dense[1] * x[1] + dense[2] * x[2];
  EXPECT_LE((out.col(1) - expected).norm(), 1e-14 * (dense[2].norm() * x[2].norm()));
  EXPECT_EQ(out.col(0).cwiseEqual(7.0).count(), n);  // the other columns untouched
  EXPECT_NEAR(sparse.quadratic_form(2, x[2].data()), x[2].dot(dense[2] * x[2]),
              1e-13 * dense[2].norm() * x[2].squaredNorm());
  EXPECT_GT(sparse.bytes(), 0u);
}

// Newmark's average acceleration conserves 1/2 v^T M v + 1/2 u^T K u exactly for an undamped linear
// system in free vibration. The undamped track (no pad, ballast, formation or rail damping, free
// ends) is set moving with a smooth initial velocity (u0 = 0, a0 = 0: consistent since C = 0 and
// K u0 = 0); over 2000 steps the energy may only drift by the round-off of the solves: relative
// 1e-11 (2000 steps x ~1e-14 per step, with margin).
TEST(TrackStepper, UndampedTrackConservesEnergyExactly) {
  model::Config config = testing::compact_config(30);
  config.pad.damping = 0.0;
  config.ballast.damping = 0.0;
  config.formation.damping = 0.0;
  config.track.ends = model::TrackEnds::Free;
  const model::Track track(config);
  const Newmark newmark = Newmark::average_acceleration(1e-4);
  BandSolver band;
  TrackStepper stepper(track, band, newmark, 0);
  const model::DofMap& dofs = track.dofs();
  for (std::int64_t node = 0; node < dofs.rail_nodes(); ++node) {
    const double x = track.rail_node_x(node) / track.length();
    stepper.velocity()[static_cast<std::size_t>(dofs.rail_deflection(node))] =
        0.05 * std::sin(std::numbers::pi * x) + 0.02 * std::sin(7 * std::numbers::pi * x);
  }
  for (std::int64_t i = 0; i < dofs.sleepers(); ++i)
    stepper.velocity()[static_cast<std::size_t>(dofs.ballast(i))] = 0.01;
  const MatrixCoefficients k_only[1] = {{1, 0, 0}};
  const SymmetricSparse k = SymmetricSparse::from_track(track, k_only);
  const auto energy = [&] {
    return 0.5 * stepper.mass_and_damping().quadratic_form(0, stepper.velocity().data()) +
           0.5 * k.quadratic_form(0, stepper.displacement().data());
  };
  const double e0 = energy();
  double max_strain = 0.0, max_drift = 0.0;
  stepper.prepare();
  for (int s = 0; s < 2000; ++s) {
    stepper.solve();
    ASSERT_TRUE(stepper.advance(nullptr));
    max_strain = std::max(max_strain, 0.5 * k.quadratic_form(0, stepper.displacement().data()));
    max_drift = std::max(max_drift, std::abs(energy() - e0));
  }
  EXPECT_GT(max_strain, 0.3 * e0);  // energy really moves between kinetic and strain
  EXPECT_LE(max_drift, 1e-11 * e0);
  std::cout << "energy drift over 2000 steps: " << max_drift / e0 << " relative\n";
}

// The whole rows hold exactly the entries (i, j) of the symmetric matrices, both triangles, in
// ascending j.
TEST(FullRows, HoldBothTrianglesOfTheSymmetricMatrices) {
  model::Config config = testing::compact_config(40);
  config.ballast.shear_stiffness = 3e7;
  config.sleeper.model = model::SleeperModel::Beam;
  const model::Track track(config);
  const MatrixCoefficients mass_and_damping[2] = {{0.0, 0.0, 1.0}, {0.0, 1.0, 0.0}};
  const SymmetricSparse upper = SymmetricSparse::from_track(track, mass_and_damping);
  const FullRows rows(upper);
  const DofIndex n = upper.size();
  std::int64_t entries = 0;
  for (DofIndex i = 0; i < n; ++i) {
    const std::uint32_t p = rows.row_pattern()[i];
    std::int32_t previous = std::numeric_limits<std::int32_t>::min();
    bool diagonal = false;
    for (std::uint32_t e = rows.pattern_start()[p]; e < rows.pattern_start()[p + 1]; ++e, ++entries) {
      const std::int32_t offset = rows.offsets()[e];
      ASSERT_GT(offset, previous);  // ascending column
      previous = offset;
      diagonal |= offset == 0;
      if (offset == 0) {
        EXPECT_EQ(rows.diagonal()[p], e);
      }
      const DofIndex j = i + offset;
      ASSERT_GE(j, 0);
      ASSERT_LT(j, n);
      for (int m = 0; m < 2; ++m) EXPECT_EQ(rows.values()[2 * e + m], upper.entry(m, i, j)) << i << ", " << j;
    }
    EXPECT_TRUE(diagonal) << i;
  }
  EXPECT_EQ(entries, 2 * upper.nonzeros() - n);  // every off-diagonal entry twice, the diagonal once
  EXPECT_LT(rows.patterns(), n / 4);             // rows repeat along the track
}

// The advance pass builds the next right-hand side M p_m + C p_c of the new state, as prepare()
// builds it from that state (a different kernel: the sums in another order, relative 1e-15), on the
// whole track and on a row range (zero state outside), across the pass's blocks of rows; rigid
// sleepers (6-DOF bays, every row type's entries in one lane loop) and beam sleepers (12-DOF bays,
// some row types entry by entry).
TEST(TrackStepper, AdvanceBuildsTheRightHandSideThatPrepareBuilds) {
  for (const auto sleeper : {model::SleeperModel::Rigid, model::SleeperModel::Beam}) {
    SCOPED_TRACE(sleeper == model::SleeperModel::Rigid ? "rigid sleepers" : "beam sleepers");
    model::Config config = testing::compact_config(150);  // 900 DOFs (rigid): several blocks of rows
    config.sleeper.model = sleeper;
    const model::Track track(config);
    const Newmark newmark = Newmark::average_acceleration(1e-4);
    BandSolver band;
    TrackStepper stepper(track, band, newmark, 0);
    const auto n = static_cast<std::size_t>(stepper.size());
    std::mt19937 random(7);
    std::uniform_real_distribution<double> value(-1.0, 1.0);
    for (const auto& [first, end] :
         {std::pair<DofIndex, DofIndex>{0, stepper.size()}, {130, 701}, {3, 129}}) {
      SCOPED_TRACE("rows " + std::to_string(first) + " to " + std::to_string(end));
      // A state and a "solution" that are zero outside [first + bandwidth, end - bandwidth).
      const DofIndex bandwidth = stepper.bandwidth();
      std::vector<double> solution(n, 0.0);
      stepper.clear_rows(0, stepper.size());
      for (DofIndex r = std::max<DofIndex>(0, first + bandwidth);
           r < std::min(stepper.size(), end - bandwidth); ++r) {
        const auto i = static_cast<std::size_t>(r);
        stepper.displacement()[i] = 1e-3 * value(random);
        stepper.velocity()[i] = 1e-2 * value(random);
        stepper.acceleration()[i] = value(random);
        solution[i] = stepper.displacement()[i] + 1e-6 * value(random);
      }
      for (std::size_t i = 0; i < n; ++i) stepper.rhs()(static_cast<Eigen::Index>(i), 0) = solution[i];
      ASSERT_TRUE(stepper.advance_range(nullptr, first, end));
      const RhsMatrix advanced = stepper.rhs();
      stepper.prepare();
      double largest = 0.0, difference = 0.0;
      for (Eigen::Index i = first; i < end; ++i) {
        largest = std::max(largest, std::abs(stepper.rhs()(i, 0)));
        difference = std::max(difference, std::abs(stepper.rhs()(i, 0) - advanced(i, 0)));
      }
      EXPECT_GT(largest, 0.0);
      EXPECT_LE(difference, 1e-14 * largest);
    }
  }
}

// The mass-damping column of a DOF, asked for again and again as a wheel's kink is (the stepper keeps
// the column's entries, direct-mapped by DOF): bit for bit (M a + C b) e_dof summed as the column
// visitor of the operators gives it, on columns asked for the first time, again, and after another
// DOF took the same slot; rigid and beam sleepers, on the right-hand side's columns 0 and 1.
TEST(TrackStepper, MassDampingColumnIsTheOperatorsColumn) {
  for (const auto sleeper : {model::SleeperModel::Rigid, model::SleeperModel::Beam}) {
    SCOPED_TRACE(sleeper == model::SleeperModel::Rigid ? "rigid sleepers" : "beam sleepers");
    model::Config config = testing::compact_config(60);
    config.sleeper.model = sleeper;
    const model::Track track(config);
    const Newmark newmark = Newmark::average_acceleration(1e-4);
    BandSolver band;
    TrackStepper stepper(track, band, newmark, 1);
    const SymmetricSparse& operators = stepper.mass_and_damping();
    const auto n = static_cast<std::size_t>(stepper.size());
    const model::DofMap& dofs = track.dofs();
    const DofIndex node = dofs.rail_deflection(dofs.rail_node_of_sleeper(20));
    // Every DOF of the track twice, in two orders: the slots' DOFs change many times.
    std::vector<DofIndex> order;
    for (int pass = 0; pass < 2; ++pass) {
      for (DofIndex d = 0; d < stepper.size(); ++d) order.push_back(pass == 0 ? d : stepper.size() - 1 - d);
    }
    order.insert(order.begin(), {node, node, node + 16, node, dofs.sleeper(30), node + 1, node + 16});
    for (const DofIndex dof : order) {
      for (const int column : {0, 1}) {
        SCOPED_TRACE("DOF " + std::to_string(dof) + ", column " + std::to_string(column));
        const double mass = 3.0 + static_cast<double>(dof), damping = 1e4 / static_cast<double>(dof + 1);
        stepper.rhs().setConstant(0.5);
        stepper.add_mass_damping_column(dof, mass, damping, column);
        std::vector<double> expected(n, 0.5);
        operators.for_each_in_column(dof, [&](DofIndex row, const double* values) {
          expected[static_cast<std::size_t>(row)] += mass * values[0] + damping * values[1];
        });
        for (std::size_t i = 0; i < n; ++i) {
          ASSERT_EQ(stepper.rhs()(static_cast<Eigen::Index>(i), column), expected[i]) << "row " << i;
          ASSERT_EQ(stepper.rhs()(static_cast<Eigen::Index>(i), 1 - column), 0.5) << "row " << i;
          // And the visitor finds every entry of the column: against the matrices' own entries
          // (the same products, summed alike but for the order of + 0.5: 1e-15 relative).
          const auto row = static_cast<DofIndex>(i);
          const double direct =
              0.5 + (mass * operators.entry(0, row, dof) + damping * operators.entry(1, row, dof));
          ASSERT_NEAR(stepper.rhs()(static_cast<Eigen::Index>(i), column), direct,
                      1e-15 * std::max(1.0, std::abs(direct)))
              << "row " << i;
        }
      }
    }
  }
}

// The bay runs: ascending, disjoint, at least two bays each, every bay of a run with the row patterns
// of its first; on a uniform track they cover all rows but the few at the ends, with the bay's DOFs
// as the period.
TEST(FullRows, FindTheBaysThatRepeat) {
  for (const auto sleeper : {model::SleeperModel::Rigid, model::SleeperModel::Beam}) {
    model::Config config = testing::compact_config(60);
    config.sleeper.model = sleeper;
    const model::Track track(config);
    const MatrixCoefficients mass_and_damping[2] = {{0.0, 0.0, 1.0}, {0.0, 1.0, 0.0}};
    const FullRows rows(SymmetricSparse::from_track(track, mass_and_damping));
    const auto n = static_cast<std::size_t>(track.dofs().size());
    const std::size_t period = rows.period();
    ASSERT_GT(period, 0u);
    std::size_t covered = 0, previous_end = 0;
    for (const FullRows::BayRun& run : rows.bay_runs()) {
      EXPECT_GE(run.first, previous_end);
      EXPECT_GE(run.bays, 2u);
      ASSERT_LE(run.first + run.bays * period, n);
      for (std::size_t b = 1; b < run.bays; ++b) {
        for (std::size_t t = 0; t < period; ++t) {
          ASSERT_EQ(rows.row_pattern()[run.first + b * period + t], rows.row_pattern()[run.first + t]);
        }
      }
      covered += run.bays * period;
      previous_end = run.first + run.bays * period;
    }
    EXPECT_GE(covered, n - 4 * period);  // the end rows (boundary elements) apart
    // The period is one sleeper bay's DOFs: 59 bays and the ends' few.
    EXPECT_LE(59 * period, n);
    EXPECT_LT(n, 60 * period);
  }
}

// The window's maxima from the magnitudes' bits are the largest absolute values, for every length
// (the vectorized loop's remainders) and with negative values, zeros of either sign, subnormals
// and huge values among them.
TEST(ActiveWindow, LargestMagnitudesAreTheLargestAbsoluteValues) {
  std::mt19937 random(11);
  std::uniform_real_distribution<double> value(-1.0, 1.0);
  std::uniform_int_distribution<int> scale(-320, 300);
  for (std::size_t rows = 0; rows < 40; ++rows) {
    std::vector<double> x[3];
    for (auto& column : x) {
      for (std::size_t r = 0; r < rows; ++r) column.push_back(std::ldexp(value(random), scale(random)));
      if (rows > 2) column[1] = -0.0;
      if (rows > 3) column[2] = -std::numeric_limits<double>::denorm_min();
    }
    const std::array<double, 3> largest = largest_magnitudes(x[0].data(), x[1].data(), x[2].data(), rows);
    for (int k = 0; k < 3; ++k) {
      double expected = 0.0;
      for (const double v : x[k]) expected = std::max(expected, std::abs(v));
      EXPECT_EQ(largest[static_cast<std::size_t>(k)], expected) << rows << " rows, array " << k;
    }
  }
}

// The envelopes are, field by field, the max and min over the steps of each rail node's
// deflection, each sleeper's and each ballast mass's displacement: steps that update a range of
// DOFs (every length, for the vectorized loop's remainders) and fold zero into others, checked
// against the fields' values step by step. Beam sleepers: DOFs that are in no field among them.
TEST(EnvelopeTracker, KeepsEachFieldsMaxAndMinOverTheSteps) {
  const model::DofMap dofs(12, 3, 5);
  const auto n = static_cast<std::size_t>(dofs.size());
  EnvelopeTracker tracker(dofs);
  const double inf = std::numeric_limits<double>::infinity();  // an entry not visited yet
  std::vector<double> rail_max(static_cast<std::size_t>(dofs.rail_nodes()), -inf),
      rail_min(rail_max.size(), inf), sleeper_max(static_cast<std::size_t>(dofs.sleepers()), -inf),
      sleeper_min(sleeper_max.size(), inf), ballast_max(sleeper_max), ballast_min(sleeper_min);
  std::mt19937 random(5);
  std::uniform_real_distribution<double> value(-1e-3, 1e-3);
  std::uniform_int_distribution<DofIndex> dof(0, dofs.size());
  const auto expect = [&](DofIndex d, double x) {  // the fields' expected envelopes, DOF d at x
    for (std::int64_t node = 0; node < dofs.rail_nodes(); ++node) {
      if (dofs.rail_deflection(node) != d) continue;
      rail_max[static_cast<std::size_t>(node)] = std::max(rail_max[static_cast<std::size_t>(node)], x);
      rail_min[static_cast<std::size_t>(node)] = std::min(rail_min[static_cast<std::size_t>(node)], x);
    }
    for (std::int64_t i = 0; i < dofs.sleepers(); ++i) {
      const auto k = static_cast<std::size_t>(i);
      if (dofs.sleeper(i) == d)
        sleeper_max[k] = std::max(sleeper_max[k], x), sleeper_min[k] = std::min(sleeper_min[k], x);
      if (dofs.ballast(i) == d)
        ballast_max[k] = std::max(ballast_max[k], x), ballast_min[k] = std::min(ballast_min[k], x);
    }
  };
  std::vector<double> u(n);
  for (int step = 0; step < 60; ++step) {
    for (double& x : u) x = value(random);
    DofIndex first = dof(random), end = dof(random);
    if (first > end) std::swap(first, end);
    tracker.update(u.data(), first, end);
    for (DofIndex d = first; d < end; ++d) expect(d, u[static_cast<std::size_t>(d)]);
    const DofIndex zero_end = std::min(first, dofs.size() / 3);
    tracker.fold_zero(0, zero_end);
    for (DofIndex d = 0; d < zero_end; ++d) expect(d, 0.0);
  }
  const Envelopes& e = tracker.envelopes();
  EXPECT_EQ(e.max.rail, rail_max);
  EXPECT_EQ(e.min.rail, rail_min);
  EXPECT_EQ(e.max.sleeper, sleeper_max);
  EXPECT_EQ(e.min.sleeper, sleeper_min);
  EXPECT_EQ(e.max.ballast, ballast_max);
  EXPECT_EQ(e.min.ballast, ballast_min);
}

// A constant load moving on an undamped Euler-Bernoulli beam on a Winkler foundation (VALIDATION §4):
// below the critical speed v_cr = (4 k EI / m^2)^(1/4) the deflection under the load is the static
// one times 1/sqrt(1 - alpha^2), alpha = v / v_cr. The beam: the default rail's EI on 600 supports
// 0.2 m apart (beta a = 0.16: a near-continuous foundation; the static deflection equals Hetenyi's
// P beta / 2k to 1e-5), pads and ballast 1e11 N/m (rigid), formation 2e6 N/m per support
// (k = 1e7 N/m^2), 1 kg sleeper and ballast masses added to the rail's 60 kg/m (m = 70 kg/m), all
// damping zero; semi-infinite ends. The load starts at a quarter of the track from a static start;
// the sudden start leaves an undamped transient that rides with the load and makes each node's
// maximum oscillate by some +-5 % about the steady value, decaying slowly. The measure is therefore
// the mean over the rail nodes between 50 % and 75 % of the track of the envelope maximum, over the
// static deflection under a load on a support. Measured: -0.15 % (alpha 0.5) and +0.7 % (alpha 0.7)
// from theory (a 1000-support track gives +0.01 % at alpha 0.5: what is left is that transient).
// Tolerances 1 % and 1.5 % of the amplification: 6x and 2x the measured errors, far below the
// 15 % and 40 % effects tested.
TEST(MovingLoad, WinklerSteadyStateAmplification) {
  for (const double alpha : {0.5, 0.7}) {
    model::Config config;
    config.rail.beam = model::BeamTheory::EulerBernoulli;
    config.track.sleepers = 600;
    config.track.sleeper_spacing = 0.2;
    config.track.elements_per_bay = 1;
    config.pad.stiffness = 1e11;
    config.pad.damping = 0.0;
    config.sleeper.mass = 1.0;
    config.ballast.mass = 1.0;
    config.ballast.stiffness = 1e11;
    config.ballast.damping = 0.0;
    config.formation.stiffness = 1e7 * 0.2;
    config.formation.damping = 0.0;
    config.vehicle.model = model::VehicleModel::MovingForce;
    config.vehicle.wheel_loads = {1e5};
    config.vehicle.wheel_offsets = {0.0};
    const model::Track track(config);
    const double ei = config.rail.youngs_modulus * config.rail.second_moment;
    const double k = track.foundation_modulus(0);
    const double m = config.rail.mass_per_length + (config.sleeper.mass + config.ballast.mass) / 0.2;
    const double v_cr = std::pow(4.0 * k * ei / (m * m), 0.25);
    config.vehicle.speed = alpha * v_cr;
    config.vehicle.start_position = 0.25 * track.length();
    config.time.duration = 0.5 * track.length() / config.vehicle.speed;
    config.time.step = 1e-4;

    BandSolver band;
    RecordingSink sink;
    run_dynamic_analysis(config, track, band, sink);

    const double x_mid = track.sleeper_x(track.middle_sleeper());
    const double x[1] = {x_mid}, load[1] = {1e5};
    BandSolver static_band;
    const std::vector<double> u = static_track_deflection(track, static_band, x, load);
    const double w_static = u[static_cast<std::size_t>(
        track.dofs().rail_deflection(track.dofs().rail_node_of_sleeper(track.middle_sleeper())))];
    const double beta = std::pow(k / (4.0 * ei), 0.25);
    EXPECT_NEAR(w_static, 1e5 * beta / (2.0 * k), 1e-5 * w_static);  // dense supports: Hetenyi

    const std::vector<double>& envelope = sink.envelopes_.max.rail;
    double sum = 0.0;
    int count = 0;
    for (std::size_t node = envelope.size() / 2; node < 3 * envelope.size() / 4; ++node, ++count)
      sum += envelope[node];
    const double amplification = sum / count / w_static;
    const double theory = 1.0 / std::sqrt(1.0 - alpha * alpha);
    EXPECT_NEAR(amplification, theory, (alpha < 0.6 ? 0.01 : 0.015) * theory) << "alpha " << alpha;
    std::cout << "alpha " << alpha << ": amplification " << amplification << ", theory " << theory << " ("
              << 100.0 * (amplification / theory - 1.0) << " %)\n";
  }
}

/// One wheel's force over a window: samples (N) every dt (s), their mean, peak-to-peak (N), and the
/// Hann-windowed DFT amplitude at any frequency; the spectrum's peak on a 1 Hz grid, 5-1000 Hz.
struct ForceSignal {
  std::vector<double> samples;
  double dt = 0.0, mean = 0.0, peak_to_peak = 0.0;
  double peak_frequency = 0.0, peak_amplitude = 0.0;

  double amplitude_at(double frequency) const {
    std::complex<double> sum = 0.0;
    const auto n = samples.size();
    for (std::size_t s = 0; s < n; ++s) {
      const double hann =
          0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * static_cast<double>(s) / static_cast<double>(n - 1));
      sum += hann * (samples[s] - mean) *
             std::exp(std::complex<double>(
                 0.0, -2.0 * std::numbers::pi * frequency * static_cast<double>(s) * dt));
    }
    return std::abs(sum);
  }
  /// Amplitude at `frequency` relative to the peak's.
  double amplitude(double frequency) const { return amplitude_at(frequency) / peak_amplitude; }
};

ForceSignal wheel_force_signal(const RecordingSink& sink, std::size_t first, double dt) {
  ForceSignal signal;
  signal.dt = dt;
  double max = -INFINITY, min = INFINITY;
  for (std::size_t s = first; s < sink.steps.size(); ++s) {
    const double f = sink.steps[s].contact_force[0];
    signal.samples.push_back(f);
    max = std::max(max, f);
    min = std::min(min, f);
    signal.mean += f;
  }
  signal.mean /= static_cast<double>(signal.samples.size());
  signal.peak_to_peak = max - min;
  for (double f = 5.0; f <= 1000.0; f += 1.0) {
    const double a = signal.amplitude_at(f);
    if (a > signal.peak_amplitude) {
      signal.peak_amplitude = a;
      signal.peak_frequency = f;
    }
  }
  return signal;
}

// No element-passing artefact (docs/dynamics.md section 5.1): on a smooth rail at 160 km/h the leading
// wheel's force over the steady window (50 to 200 ms) must not depend on the rail mesh. Without the loaded
// element's interior compliance in the contact, this model swings 11.8 kN peak to peak with 2
// elements per bay and peaks at v/dx = 162 Hz (measured, docs/dynamics.md); with it: 7.08 kN at 2,
// 7.07 kN at 6 elements per bay (0.2 %), both peaking at the sleeper-passing frequency v/a = 80.8 Hz.
// Bounds: peak-to-peak within 5 %; the peak within one frequency bin (1/T = 6.7 Hz)
// of v/a; the second harmonic 2 v/a (= v/dx for 2 elements per bay, where the artefact would sit)
// within 5 % of the same relative amplitude for both meshes (measured 0.437 vs 0.434).
TEST(MovingLoad, NoElementPassingArtefact) {
  ForceSignal signals[2];
  const int meshes[2] = {2, 6};
  model::Config config = testing::compact_config(60);
  config.time.duration = 0.2;
  for (int k = 0; k < 2; ++k) {
    config.track.elements_per_bay = meshes[k];
    const model::Track track(config);
    BandSolver band;
    RecordingSink sink;
    run_dynamic_analysis(config, track, band, sink);
    signals[k] = wheel_force_signal(sink, 500, config.time.step);
  }
  const double sleeper_passing = config.vehicle.speed / config.track.sleeper_spacing;
  const double bin = 1.0 / (0.15);
  EXPECT_NEAR(signals[1].peak_to_peak, signals[0].peak_to_peak, 0.05 * signals[0].peak_to_peak);
  for (const ForceSignal& s : signals) {
    EXPECT_NEAR(s.peak_frequency, sleeper_passing, bin);
    EXPECT_GT(s.peak_to_peak, 0.0);
  }
  const double harmonic[2] = {signals[0].amplitude(2 * sleeper_passing),
                              signals[1].amplitude(2 * sleeper_passing)};
  EXPECT_NEAR(harmonic[1], harmonic[0], 0.05 * harmonic[0]);
  std::cout << "peak to peak: " << signals[0].peak_to_peak << " N (2 per bay), " << signals[1].peak_to_peak
            << " N (6 per bay); spectrum peaks " << signals[0].peak_frequency << ", "
            << signals[1].peak_frequency << " Hz (v/a = " << sleeper_passing
            << " Hz); 2 v/a relative amplitude " << harmonic[0] << ", " << harmonic[1] << "\n";
}

// Continuity across element boundaries (docs/dynamics.md section 5). On a smooth rail the wheel's
// contact force and the rail deflection under it vary smoothly as the wheel crosses a rail node that
// has no support under it: no numerical event happens there. Before the contact patch and the
// massless rail kink, the loaded node had to take the shear kink's velocity jump -v f / kappa G A
// (1.8 cm/s) through its mass (~rho A L): at every such node the force dropped 1.2 kN in one step
// (20 x the smooth variation) and rang at ~2 kHz, and the rail deflection under the wheel jumped 1 um
// in one step (measured on the ICE2 default, steps of 4.4 mm). Here, with 2 elements per bay (the
// mid-span nodes are element boundaries without supports), for every mid-span node the leading wheel
// crosses in the steady window, the largest step-to-step change of force and of rail deflection while
// its patch touches the node must stay within 2 x the largest change over the half element before
// (the smooth variation there; over nodes on a support the point pad's own shear kink makes the
// force change faster, physically, so they are not in this test). Measured: ratios ~1.
TEST(MovingLoad, ContactForceAndRailDeflectionAreContinuousAcrossElementBoundaries) {
  model::Config config = testing::compact_config(60);
  config.time.duration = 0.2;
  const model::Track track(config);
  BandSolver band;
  RecordingSink sink;
  run_dynamic_analysis(config, track, band, sink);
  const double le = track.element_length(0), half = model::contact_patch_half_length(config, track);
  const double advance = config.vehicle.speed * config.time.step;
  const int per_bay = config.track.elements_per_bay;
  double worst_force = 0.0, worst_deflection = 0.0;
  int crossings = 0;
  for (std::int64_t node = 1; node + 1 < track.dofs().rail_nodes(); ++node) {
    if (node % per_bay == 0) continue;  // a node over a support
    const double xk = track.rail_node_x(node);
    double jump_force = 0.0, jump_deflection = 0.0, smooth_force = 0.0, smooth_deflection = 0.0;
    bool touched = false;
    for (std::size_t s = 1; s < sink.steps.size(); ++s) {
      if (sink.steps[s].time < 0.05) continue;
      const double x = sink.steps[s].wheel_position[0];
      const double df = std::abs(sink.steps[s].contact_force[0] - sink.steps[s - 1].contact_force[0]);
      const double dw =
          std::abs(sink.steps[s].rail_deflection_at_wheel[0] - sink.steps[s - 1].rail_deflection_at_wheel[0]);
      if (std::abs(x - xk) <= half + advance) {
        touched = true;
        jump_force = std::max(jump_force, df);
        jump_deflection = std::max(jump_deflection, dw);
      } else if (x >= xk - 0.5 * le && x < xk - half - advance) {
        smooth_force = std::max(smooth_force, df);
        smooth_deflection = std::max(smooth_deflection, dw);
      }
    }
    if (!touched || smooth_force == 0.0) continue;  // not crossed in the window (or its run-up not seen)
    ++crossings;
    EXPECT_LE(jump_force, 2.0 * smooth_force) << "node " << node << " at x = " << xk << " m";
    EXPECT_LE(jump_deflection, 2.0 * smooth_deflection) << "node " << node << " at x = " << xk << " m";
    worst_force = std::max(worst_force, jump_force / smooth_force);
    worst_deflection = std::max(worst_deflection, jump_deflection / smooth_deflection);
  }
  EXPECT_GE(crossings, 10);
  std::cout << crossings << " mid-span node crossings: largest step change / smooth variation " << worst_force
            << " (force), " << worst_deflection << " (rail deflection under the wheel)\n";
}

// The rail's acceleration under passing wheels converges as the mesh is refined. A point load on a
// Timoshenko rail gives the material under it a velocity jump (a Dirac acceleration); a discrete node
// of mass ~rho A L made it finite but mesh dependent: the ICE2 default's mid-span maximum went 23.8,
// 27.5, 50.9, 215 g at 2, 4, 8, 16 elements per bay. With the contact patch (the kink passes a point
// in 2h / v = 0.32 ms) and the kink's nodal share carried without mass it is 4.8, 4.2, 4.2, 4.4 g
// (docs/dynamics.md). Here the compact car, run until all four wheels have passed the probes: the
// mid-span probe's largest |a| after the start-up (t >= 50 ms) at 8 elements per bay within 20 % of
// that at 2 (measured below), and the wheel force's largest value within 1 %.
TEST(MovingLoad, RailAccelerationConvergesWithTheMesh) {
  model::Config config = testing::compact_config(60);
  config.time.duration = 0.35;
  double acceleration[2] = {0.0, 0.0}, force[2] = {0.0, 0.0};
  const int meshes[2] = {2, 8};
  for (int k = 0; k < 2; ++k) {
    config.track.elements_per_bay = meshes[k];
    const model::Track track(config);
    BandSolver band;
    RecordingSink sink;
    run_dynamic_analysis(config, track, band, sink);
    for (const auto& s : sink.steps) {
      if (s.time < 0.05) continue;
      acceleration[k] =
          std::max(acceleration[k], std::abs(s.probe[static_cast<int>(Probe::RailMidspan)].acceleration));
      for (double f : s.contact_force) force[k] = std::max(force[k], f);
    }
  }
  EXPECT_NEAR(acceleration[1], acceleration[0], 0.2 * acceleration[0]);
  EXPECT_NEAR(force[1], force[0], 0.01 * force[0]);
  std::cout << "mid-span rail acceleration " << acceleration[0] / kGravity << " g (2 per bay), "
            << acceleration[1] / kGravity << " g (8 per bay); largest wheel force " << force[0] << ", "
            << force[1] << " N\n";
}

}  // namespace
}  // namespace dati::solver
