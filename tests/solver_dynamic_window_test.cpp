// The active-window time step (docs/dynamics.md section 10): with solver.window_tolerance
// > 0 each step solves and updates only the DOF window around the train and its wake; the state
// outside is exactly zero. These tests hold it to the full solve (window_tolerance = 0) on the cases
// below (docs/dynamics.md section 10), and check that the window follows the train and leaves the far ends
// untouched.
//
// Accuracy measure: for every quantity (each probe's displacement, velocity and acceleration, each
// wheel's contact force, each envelope entry) the largest difference over the run divided by that
// quantity's largest magnitude over the run. Bound 1e-9. The floor is not the window:
// two full solves with different solvers (band vs frontal, other summation orders) already differ by
// ~1e-10 on these measures (the contact Newton stops at a residual of ~1e-13 and the 4e8 of a0 lifts
// the rounding of u into the accelerations), and the windowed runs stay at that level.

#include <algorithm>
#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "model/train.hpp"
#include "solver/band_solver.hpp"
#include "solver/dynamic_analysis.hpp"
#include "solver/frontal_solver.hpp"
#include "solver_dynamic_testing.hpp"

namespace dati::solver {
namespace {

using testing::RecordingSink;

/// Largest |a - b| / max |a| over one quantity's history, 0 when both are zero throughout.
struct Deviation {
  double worst = 0.0;
  std::string where;
  void add(const std::string& name, const std::vector<double>& a, const std::vector<double>& b) {
    ASSERT_EQ(a.size(), b.size()) << name;
    double peak = 0.0, difference = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) {
      peak = std::max(peak, std::abs(a[i]));
      difference = std::max(difference, std::abs(a[i] - b[i]));
    }
    const double relative = peak > 0.0 ? difference / peak : difference;
    if (relative > worst || where.empty()) {
      worst = std::max(worst, relative);
      if (relative >= worst) where = name;
    }
  }
};

/// The accuracy measure above, over probes, contact forces and envelopes.
Deviation compare_runs(const RecordingSink& full, const RecordingSink& windowed) {
  Deviation d;
  EXPECT_EQ(full.steps.size(), windowed.steps.size());
  if (full.steps.size() != windowed.steps.size()) return d;
  const auto history = [&](const RecordingSink& sink, auto value) {
    std::vector<double> h;
    for (const auto& s : sink.steps) h.push_back(value(s));
    return h;
  };
  for (int k = 0; k < kProbeCount; ++k) {
    const std::string probe = "probe " + std::to_string(k);
    d.add(probe + " displacement", history(full, [&](const auto& s) { return s.probe[k].displacement; }),
          history(windowed, [&](const auto& s) { return s.probe[k].displacement; }));
    d.add(probe + " velocity", history(full, [&](const auto& s) { return s.probe[k].velocity; }),
          history(windowed, [&](const auto& s) { return s.probe[k].velocity; }));
    d.add(probe + " acceleration", history(full, [&](const auto& s) { return s.probe[k].acceleration; }),
          history(windowed, [&](const auto& s) { return s.probe[k].acceleration; }));
  }
  d.add("pad force", history(full, [](const auto& s) { return s.pad_force; }),
        history(windowed, [](const auto& s) { return s.pad_force; }));
  d.add("ballast force", history(full, [](const auto& s) { return s.ballast_force; }),
        history(windowed, [](const auto& s) { return s.ballast_force; }));
  const std::size_t wheels = full.steps.front().contact_force.size();
  for (std::size_t j = 0; j < wheels; ++j) {
    d.add("contact force " + std::to_string(j),
          history(full, [&](const auto& s) { return s.contact_force[j]; }),
          history(windowed, [&](const auto& s) { return s.contact_force[j]; }));
  }
  // Envelopes: each field as one quantity (its entries relative to the field's peak).
  d.add("envelope max rail", full.envelopes_.max.rail, windowed.envelopes_.max.rail);
  d.add("envelope min rail", full.envelopes_.min.rail, windowed.envelopes_.min.rail);
  d.add("envelope max sleeper", full.envelopes_.max.sleeper, windowed.envelopes_.max.sleeper);
  d.add("envelope min sleeper", full.envelopes_.min.sleeper, windowed.envelopes_.min.sleeper);
  d.add("envelope max ballast", full.envelopes_.max.ballast, windowed.envelopes_.max.ballast);
  d.add("envelope min ballast", full.envelopes_.min.ballast, windowed.envelopes_.min.ballast);
  return d;
}

struct WindowedRun {
  RecordingSink sink;
  RunSummary summary;
  DynamicTimings timings;
  SolverStatistics solver;
};

WindowedRun run(model::Config config, double tolerance, bool frontal = false) {
  config.solver.window_tolerance = tolerance;
  const model::Track track(config);
  WindowedRun result;
  std::unique_ptr<LinearSolver> solver;
  if (frontal) {
    solver = std::make_unique<FrontalSolver>();
  } else {
    solver = std::make_unique<BandSolver>();
  }
  result.summary = run_dynamic_analysis(config, track, *solver, result.sink, {}, result.timings);
  result.solver = solver->statistics();
  return result;
}

/// Runs `config` with the full solve and windowed at 1e-12, checks the 1e-9 bound, and that the
/// window was a small part of the track; returns the deviation.
double expect_windowed_equals_full(const model::Config& config, const std::string& label,
                                   bool frontal = false) {
  const WindowedRun full = run(config, 0.0, frontal);
  const WindowedRun windowed = run(config, 1e-12, frontal);
  const Deviation d = compare_runs(full.sink, windowed.sink);
  const model::Track track(config);
  EXPECT_LE(d.worst, 1e-9) << label << ": worst at " << d.where;
  EXPECT_GT(windowed.timings.window_reach, 0) << label;
  EXPECT_FALSE(full.summary.window.windowed) << label;
  EXPECT_TRUE(windowed.summary.window.windowed) << label;
  EXPECT_LE(windowed.summary.window.largest_dropped, 1e-12) << label;
  EXPECT_LE(windowed.timings.largest_step_window, track.dofs().size()) << label;
  std::cout << label << ": windowed vs full " << d.worst << " (" << d.where << "); reach "
            << windowed.timings.window_reach << " DOFs, window mean " << windowed.timings.mean_step_window
            << " max " << windowed.timings.largest_step_window << " of " << track.dofs().size() << " DOFs\n";
  return d.worst;
}

/// testing::compact_config(sleepers) run until the train has passed the probe sleeper in the middle.
model::Config whole_passage(std::int64_t sleepers) {
  model::Config config = testing::compact_config(sleepers);
  config.time.duration = 0.0;
  return config;
}

/// The paper's coach on a track three coach lengths long, for a short stretch of its passage.
model::Config long_config(std::int64_t sleepers, double duration) {
  model::Config config;
  config.track.sleepers = sleepers;
  config.time.duration = duration;
  return config;
}

// Whole passages (time.duration = 0: until the last wheel is past the probe sleeper in the middle),
// so that every probe's history holds the train's passage and its peak is the passage's.
TEST(DynamicWindow, SingleCarEqualsTheFullSolve) {
  expect_windowed_equals_full(long_config(120, 0.0), "single car (band)");
}

TEST(DynamicWindow, FrontalSolverEqualsTheFullSolve) {
  expect_windowed_equals_full(long_config(120, 0.0), "single car (frontal)", true);
}

TEST(DynamicWindow, ThreeCarTrainEqualsTheFullSolve) {
  model::Config config = whole_passage(120);
  config.vehicle.count = 3;
  expect_windowed_equals_full(config, "three cars");
}

TEST(DynamicWindow, DeepDipWithLossOfContactEqualsTheFullSolve) {
  model::Config config = whole_passage(120);
  testing::add_v_shape_ahead(config, 0.3, 0.6, 3e-3);
  const WindowedRun full = run(config, 0.0);
  bool lost_contact = false;
  for (const auto& s : full.sink.steps) lost_contact = lost_contact || s.contact_force[0] == 0.0;
  EXPECT_TRUE(lost_contact);  // the case is what it says
  expect_windowed_equals_full(config, "deep dip");
}

TEST(DynamicWindow, RestStartEqualsTheFullSolve) {
  model::Config config = whole_passage(120);
  config.analysis.start = model::StartState::Rest;
  expect_windowed_equals_full(config, "rest start");
}

TEST(DynamicWindow, HangingSleepersEqualTheFullSolve) {
  model::Config config = whole_passage(120);
  const std::vector<model::Wheel> wheels = model::train_wheels(config.vehicle);
  const double start = model::train_motion(config, wheels).leading_start;
  for (int k = 0; k < 3; ++k)
    testing::add_hanging_sleeper(
        config, static_cast<std::int64_t>(start / config.track.sleeper_spacing) + 2 + 3 * k, 0.2e-3);
  testing::add_hanging_sleeper(config, 110, 0.1e-3);  // one the train never reaches: its link stays open
  expect_windowed_equals_full(config, "hanging sleepers");
}

TEST(DynamicWindow, FlexibleSleeperEqualsTheFullSolve) {
  model::Config config = whole_passage(100);
  config.sleeper.model = model::SleeperModel::Beam;
  expect_windowed_equals_full(config, "flexible sleeper");
}

TEST(DynamicWindow, MovingForcesEqualTheFullSolve) {
  model::Config config = whole_passage(120);
  config.vehicle.model = model::VehicleModel::MovingForce;
  config.vehicle.wheel_loads = {97854.75, 97854.75};
  config.vehicle.wheel_offsets = {0.0, 2.5};
  expect_windowed_equals_full(config, "moving forces");
}

/// A solver that records the union of the windows solved through it (and forwards everything).
class WindowLog : public LinearSolver {
 public:
  explicit WindowLog(LinearSolver& inner) : inner_(inner) {}
  void analyze(const MatrixStream& matrix) override { inner_.analyze(matrix); }
  void factorize(const MatrixStream& matrix) override {
    inner_.factorize(matrix);
    lowest = highest = -1;
    full_solves = 0;
  }
  void solve(Eigen::Ref<RhsMatrix> rhs) override {
    inner_.solve(rhs);
    ++full_solves;
  }
  void solve_window(Eigen::Ref<RhsMatrix> rhs, DofIndex first) override {
    inner_.solve_window(rhs, first);
    lowest = lowest < 0 ? first : std::min(lowest, first);
    highest = std::max<DofIndex>(highest, first + rhs.rows() - 1);
    last_first = first;
  }
  bool windowed_solves() const override { return inner_.windowed_solves(); }
  SolverStatistics statistics() const override { return inner_.statistics(); }
  DofIndex lowest = -1, highest = -1;
  DofIndex last_first = -1;  ///< first DOF of the last window solved
  std::int64_t full_solves = 0;

 private:
  LinearSolver& inner_;
};

// The window follows the train: on a track 20 times the train's reach, a run in which the train
// travels 9 m solves only around it. The frontal solver in core counts the factor records it reads:
// with 64 KiB records (~900 DOFs, ~85 m of track each) the windows of the whole run touch the records
// of the first ~100 m, never those of the far end; lowest/highest_dof_solved bound the union of the
// windows. (The static start solves K on the whole track; these counters restart at the
// factorization of the effective stiffness.)
TEST(DynamicWindow, FarEndsOfALongTrackAreNeverTouched) {
  model::Config config = long_config(2000, 0.2);  // 1.1 km, 12k DOFs
  config.solver.window_tolerance = 1e-12;
  const model::Track track(config);
  FrontalOptions options;
  options.block_bytes = std::size_t{16} << 10;
  FrontalSolver frontal(options);
  WindowLog log(frontal);
  testing::NullSink sink;
  DynamicTimings timings;
  const RunSummary summary = run_dynamic_analysis(config, track, log, sink, {}, timings);
  EXPECT_EQ(log.full_solves, 0);
  // The summary's window figures: what the window set to zero as it moved on was below the
  // tolerance (and not nothing: the static start's bowl behind the train dies out and is dropped).
  EXPECT_TRUE(summary.window.windowed);
  EXPECT_GT(summary.window.largest_dropped, 0.0);
  EXPECT_LE(summary.window.largest_dropped, config.solver.window_tolerance);
  EXPECT_EQ(summary.window.largest_dofs, timings.largest_step_window);
  EXPECT_LT(summary.window.mean_dofs,
            static_cast<double>(track.dofs().size()) / 5.0);  // after the factorization of K^: windows only
  EXPECT_EQ(log.lowest, frontal.statistics().lowest_dof_solved);
  EXPECT_EQ(log.highest, frontal.statistics().highest_dof_solved);
  const SolverStatistics statistics = frontal.statistics();
  const std::vector<model::Wheel> wheels = model::train_wheels(config.vehicle);
  const model::TrainMotion motion = model::train_motion(config, wheels);
  const double front = motion.leading_start + config.vehicle.speed * config.time.duration;
  const double rear = motion.leading_start - wheels.back().offset;
  // Every window lies within the train's span plus what the train has set in motion: behind, the
  // static start's neighbourhood; ahead, the waves the start sends along the rail, which run ahead
  // of the train at up to ~500 m/s at the 1e-12 level in the first 0.2 s (measured: 104 m ahead of
  // the leading wheel at 0.2 s); bound 150 m.
  const model::DofMap& dofs = track.dofs();
  const auto dof_at = [&](double x) {
    const auto node = static_cast<std::int64_t>(std::clamp(x, 0.0, track.length()) / track.element_length(0));
    return dofs.rail_deflection(std::min(node, dofs.rail_nodes() - 1));
  };
  EXPECT_GE(statistics.lowest_dof_solved, dof_at(rear - 150.0));
  EXPECT_LE(statistics.highest_dof_solved, dof_at(front + 150.0));
  EXPECT_LT(statistics.highest_dof_solved, dofs.size() / 5);
  EXPECT_GT(statistics.window_solves, 1000);
  const std::uint64_t records = frontal.predicted_chunks();
  EXPECT_GT(records, 20u);
  // Records read per solve: the window's few, not the whole factor.
  EXPECT_LT(statistics.factor_records_read, 6u * static_cast<std::uint64_t>(statistics.solves));
  std::cout << "window DOFs [" << statistics.lowest_dof_solved << ", " << statistics.highest_dof_solved
            << "] of " << dofs.size() << "; " << statistics.factor_records_read << " records read in "
            << statistics.solves << " solves (" << records << " records in the factor); mean window "
            << timings.mean_step_window << " DOFs\n";
}

// Behind the train on the paper's undamped rail (rail.damping_ratio_* = 0) the window's tail never
// detaches with the average-acceleration rule (newmark_gamma = 1/2): the wake keeps modes above what
// the time step resolves (measured ~6.7 kHz, omega dt ~ 4 at dt = 1e-4 s; 2 rail elements per bay
// cannot resolve their ~0.6 m wavelength either), which the rule carries without any damping for
// ever, at ~1e-3 of the run's largest acceleration; so the first DOF of every window stays at the
// start of the track. The slightly dissipative rule newmark_gamma = 0.505 (beta = (1/2 + gamma)^2 / 4)
// damps them, and the tail follows the train (docs/dynamics.md section 10). Here: the train travels
// 178 m from the start of a 330 m track.
TEST(DynamicWindow, UnresolvedModesHoldTheTailUnlessTheRuleDampsThem) {
  const auto last_window_first = [](double gamma) {
    model::Config config = long_config(600, 4.0);
    config.time.newmark_gamma = gamma;
    config.time.newmark_beta = 0.25 * (0.5 + gamma) * (0.5 + gamma);
    config.solver.window_tolerance = 1e-12;
    const model::Track track(config);
    BandSolver band;
    WindowLog log(band);
    testing::NullSink sink;
    DynamicTimings timings;
    run_dynamic_analysis(config, track, log, sink, {}, timings);
    const std::vector<model::Wheel> wheels = model::train_wheels(config.vehicle);
    const model::TrainMotion motion = model::train_motion(config, wheels);
    const double rear =
        motion.leading_start - wheels.back().offset + config.vehicle.speed * config.time.duration;
    const double tail =
        static_cast<double>(log.last_first) / static_cast<double>(track.dofs().size()) * track.length();
    std::cout << "newmark_gamma " << gamma << ": the last window starts at x = " << tail
              << " m, the rear wheel at " << rear << " m; mean window " << timings.mean_step_window << " of "
              << track.dofs().size() << " DOFs\n";
    return std::pair{tail, rear};
  };
  const auto [undamped_tail, rear] = last_window_first(0.5);
  EXPECT_LT(undamped_tail, 1.0);  // the start of the track, where the train was at t = 0
  const auto [damped_tail, damped_rear] = last_window_first(0.505);
  EXPECT_GT(damped_tail, 20.0);                 // the wake at the start has died out and was dropped
  EXPECT_GT(damped_tail, damped_rear - 160.0);  // the tail follows the train (measured 134 m behind)
}

}  // namespace
}  // namespace dati::solver
