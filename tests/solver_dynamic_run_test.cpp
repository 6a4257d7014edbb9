// run_dynamic_analysis as a whole: the sink protocol and layout, the static-equilibrium start (zero
// initial acceleration, no transient) against the rest start, interruption and progress, numerical
// failure, and the same histories from the band, CHOLMOD and frontal solvers.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <optional>

#include "model/input_error.hpp"
#include "model/train.hpp"
#include "solver/band_solver.hpp"
#include "solver/cholmod_solver.hpp"
#include "solver/dynamic_analysis.hpp"
#include "solver/linear_solver.hpp"
#include "solver_dynamic_testing.hpp"

namespace dati::solver {
namespace {

using testing::RecordingSink;

constexpr int kRailSupport = static_cast<int>(Probe::RailSupport);

TEST(DynamicRun, SinkProtocolLayoutAndMaxima) {
  model::Config config = testing::compact_config(40);
  config.time.duration = 0.01;
  const model::Track track(config);
  BandSolver band;
  RecordingSink sink;
  const RunSummary summary = run_dynamic_analysis(config, track, band, sink);
  const RunLayout& layout = sink.layout_;
  EXPECT_EQ(sink.begins, 1);
  EXPECT_EQ(sink.ends, 1);
  EXPECT_EQ(summary.status, RunStatus::Completed);
  EXPECT_EQ(layout.analysis, model::AnalysisType::Dynamic);
  EXPECT_EQ(layout.steps, 100);
  EXPECT_EQ(summary.steps, 100);
  ASSERT_EQ(sink.steps.size(), 101u);  // the initial state (step 0) and every step
  EXPECT_EQ(layout.dofs, track.dofs().size());
  EXPECT_EQ(layout.rail_node_x.size(), static_cast<std::size_t>(track.dofs().rail_nodes()));
  EXPECT_EQ(layout.sleeper_x.size(), 40u);
  EXPECT_EQ(layout.wheels, 4);
  EXPECT_EQ(layout.vehicle_dofs, 10);
  EXPECT_EQ(layout.vehicle_dof_names[9], "vehicle 0 wheelset 4");
  EXPECT_EQ(layout.probe_sleeper, 19);
  EXPECT_DOUBLE_EQ(layout.probe_midspan_x, 19.5 * 0.55);
  EXPECT_EQ(layout.time_step, 1e-4);
  EXPECT_NEAR(layout.static_wheel_load, 97854.75, 0.01);
  EXPECT_EQ(summary.solver.name, "band");
  for (std::size_t s = 0; s < sink.steps.size(); ++s) {
    EXPECT_EQ(sink.steps[s].step, static_cast<std::int64_t>(s));
    EXPECT_NEAR(sink.steps[s].time, 1e-4 * static_cast<double>(s), 1e-15);
    ASSERT_EQ(sink.steps[s].contact_force.size(), 4u);
    ASSERT_EQ(sink.steps[s].vehicle_displacement.size(), 10u);
  }
  // Wheels advance at the train speed.
  EXPECT_NEAR(sink.steps[100].wheel_position[0] - sink.steps[0].wheel_position[0],
              0.01 * config.vehicle.speed, 1e-12);
  // Maxima are exactly the maxima of the recorded values.
  double support = 0.0, force_max = 0.0, force_min = INFINITY, pad = 0.0;
  for (const auto& s : sink.steps) {
    support = std::max(support, std::abs(s.probe[kRailSupport].displacement));
    pad = std::max(pad, std::abs(s.pad_force));
    for (double f : s.contact_force) {
      force_max = std::max(force_max, f);
      force_min = std::min(force_min, f);
    }
  }
  EXPECT_EQ(summary.maxima.probe[kRailSupport].displacement, support);
  EXPECT_EQ(summary.maxima.wheel_rail_force_max, force_max);
  EXPECT_EQ(summary.maxima.wheel_rail_force_min, force_min);
  EXPECT_EQ(summary.maxima.rail_sleeper_force, pad);
  // Envelopes: one entry per rail node / sleeper, max >= min, and the probe node's envelope
  // brackets its recorded history.
  const Envelopes& e = sink.envelopes_;
  ASSERT_EQ(e.max.rail.size(), layout.rail_node_x.size());
  ASSERT_EQ(e.min.ballast.size(), 40u);
  for (std::size_t i = 0; i < e.max.rail.size(); ++i) EXPECT_GE(e.max.rail[i], e.min.rail[i]);
  const auto probe_node = static_cast<std::size_t>(track.dofs().rail_node_of_sleeper(19));
  for (const auto& s : sink.steps) {
    EXPECT_LE(s.probe[kRailSupport].displacement, e.max.rail[probe_node]);
    EXPECT_GE(s.probe[kRailSupport].displacement, e.min.rail[probe_node]);
  }
}

// Standing still, a static start must stay exactly where it is: every recorded acceleration and
// velocity is round-off (the static residual F - K u0 ~ 1e-16 |K| |u| gives accelerations
// ~a0 * 1e-21 m ~ 1e-12 m/s^2; the contact Newton's 1e-13 relative residual ~1e-17 m of wheel
// position gives ~1e-8 m/s^2): bound 1e-6 m/s^2, against g = 9.81 for the rest start's drop.
TEST(DynamicRun, StaticStartStandingStillHasNoTransient) {
  model::Config config = testing::compact_config(40);
  config.vehicle.speed = 0.0;
  config.time.duration = 0.02;
  const model::Track track(config);
  BandSolver band;
  RecordingSink sink;
  run_dynamic_analysis(config, track, band, sink);
  const double p = sink.layout_.static_wheel_load;
  const auto& first = sink.steps.front();
  double max_acceleration = 0.0, max_velocity = 0.0, max_force_change = 0.0, max_drift = 0.0;
  for (const auto& s : sink.steps) {
    for (int k = 0; k < kProbeCount; ++k) {
      max_acceleration = std::max(max_acceleration, std::abs(s.probe[k].acceleration));
      max_velocity = std::max(max_velocity, std::abs(s.probe[k].velocity));
      max_drift = std::max(max_drift, std::abs(s.probe[k].displacement - first.probe[k].displacement));
    }
    for (std::size_t d = 0; d < s.vehicle_acceleration.size(); ++d) {
      max_acceleration = std::max(max_acceleration, std::abs(s.vehicle_acceleration[d]));
      max_velocity = std::max(max_velocity, std::abs(s.vehicle_velocity[d]));
    }
    for (double f : s.contact_force) max_force_change = std::max(max_force_change, std::abs(f - p));
  }
  EXPECT_LE(max_acceleration, 1e-6);
  EXPECT_LE(max_velocity, 1e-9);  // dt * 1e-6 m/s^2 over 200 steps, with margin
  EXPECT_LE(max_drift, 1e-12);    // m, against a static deflection of ~1 mm
  EXPECT_LE(max_force_change, 1e-9 * p);
  // The initial state itself: zero velocity and acceleration exactly.
  for (int k = 0; k < kProbeCount; ++k) {
    EXPECT_EQ(first.probe[k].acceleration, 0.0);
    EXPECT_EQ(first.probe[k].velocity, 0.0);
  }
  for (double a : first.vehicle_acceleration) EXPECT_EQ(a, 0.0);
  std::cout << "standing still: max |a| " << max_acceleration << " m/s^2, max |f - P| " << max_force_change
            << " N\n";
}

// At 160 km/h the static start is not the moving steady state (the rail bowl does not yet travel
// with the load), so some start-up response is physical; "no transient" means it is no larger than
// the steady sleeper-passing response itself. Measured (compact car, 60 sleepers): the largest
// |f - P| in the first 10 ms is 1.24 x that of the steady window 50-100 ms, the first step's
// largest vehicle acceleration 0.46 x the steady one. The rest start drops the car: free fall (g) at
// t = 0, wheel forces from 0 to far above P: an early swing of 17 x the steady one. Bounds: static
// start <= 1.5 x steady (force) and <= 1 x steady (first-step acceleration); rest start >= 5 x.
TEST(DynamicRun, StaticStartVersusRestStart) {
  model::Config config = testing::compact_config(60);
  config.time.duration = 0.1;
  const model::Track track(config);
  RecordingSink from_static, from_rest;
  {
    BandSolver band;
    run_dynamic_analysis(config, track, band, from_static);
  }
  config.analysis.start = model::StartState::Rest;
  {
    BandSolver band;
    run_dynamic_analysis(config, track, band, from_rest);
  }
  const double p = from_static.layout_.static_wheel_load;
  // Largest |f - P| over all wheels and the largest vehicle |a| in steps [first, last].
  const auto force_swing = [&](const RecordingSink& sink, std::size_t first, std::size_t last) {
    double d = 0.0;
    for (std::size_t s = first; s <= last; ++s) {
      for (double f : sink.steps[s].contact_force) d = std::max(d, std::abs(f - p));
    }
    return d;
  };
  const auto acceleration = [](const RecordingSink& sink, std::size_t first, std::size_t last) {
    double a = 0.0;
    for (std::size_t s = first; s <= last; ++s) {
      for (double value : sink.steps[s].vehicle_acceleration) a = std::max(a, std::abs(value));
    }
    return a;
  };
  ASSERT_EQ(from_static.steps.size(), 1001u);
  const double steady_swing = force_swing(from_static, 500, 1000);
  const double steady_acceleration = acceleration(from_static, 500, 1000);
  EXPECT_LE(force_swing(from_static, 0, 100), 1.5 * steady_swing);
  EXPECT_LE(acceleration(from_static, 1, 1), steady_acceleration);
  EXPECT_GE(force_swing(from_rest, 0, 100), 5.0 * steady_swing);
  // Rest start: the car falls freely at t = 0 (consistent initial acceleration g, no contact force).
  for (int d : {0, 2, 4, 6, 7, 8, 9}) {
    EXPECT_NEAR(from_rest.steps[0].vehicle_acceleration[static_cast<std::size_t>(d)], kGravity, 1e-12);
  }
  for (double f : from_rest.steps[0].contact_force) EXPECT_EQ(f, 0.0);
  std::cout << "early/steady force swing: static start " << force_swing(from_static, 0, 100) / steady_swing
            << ", rest start " << force_swing(from_rest, 0, 100) / steady_swing
            << "; first-step/steady vehicle |a|: static start "
            << acceleration(from_static, 1, 1) / steady_acceleration << "\n";
}

TEST(DynamicRun, InterruptFinishesTheStepAndReportsInterrupted) {
  model::Config config = testing::compact_config(40);
  config.time.duration = 0.01;
  const model::Track track(config);
  BandSolver band;
  RecordingSink sink;
  std::atomic<bool> stop{false};
  std::int64_t calls = 0, planned = 0;
  RunControl control;
  control.stop_requested = &stop;
  control.progress = [&](std::int64_t done, std::int64_t total) {
    ++calls;
    planned = total;
    EXPECT_EQ(done, calls);
    if (done == 10) stop = true;
  };
  const RunSummary summary = run_dynamic_analysis(config, track, band, sink, control);
  EXPECT_EQ(summary.status, RunStatus::Interrupted);
  EXPECT_EQ(summary.steps, 10);
  EXPECT_EQ(calls, 10);
  EXPECT_EQ(planned, 100);
  EXPECT_EQ(sink.steps.size(), 11u);
  EXPECT_EQ(sink.ends, 1);
  EXPECT_EQ(sink.summary_.status, RunStatus::Interrupted);
}

// A bump 1e300 m high ahead of the train: when the leading wheel reaches it the Hertz force
// overflows and the state stops being finite; the run must stop with NumericalFailure naming the
// step and time, after closing the sink with status Failed. (An unstable integrator cannot be asked
// for: Newmark with beta = 0.01, only conditionally stable, is refused before the run.)
TEST(DynamicRun, OverflowAtABumpStopsWithNumericalFailure) {
  model::Config config = testing::compact_config(40);
  config.time.duration = 0.05;
  {
    model::Config unstable = config;
    unstable.time.newmark_beta = 0.01;
    const model::Track track(unstable);
    BandSolver band;
    RecordingSink sink;
    EXPECT_THROW(run_dynamic_analysis(unstable, track, band, sink), model::InputError);
  }
  testing::add_v_shape_ahead(config, 0.2, 0.6, -1e300);
  const model::Track track(config);
  BandSolver band;
  RecordingSink sink;
  try {
    run_dynamic_analysis(config, track, band, sink);
    FAIL() << "expected NumericalFailure";
  } catch (const NumericalFailure& e) {
    const std::string what = e.what();
    EXPECT_GT(e.step(), 0);
    EXPECT_NE(what.find("step " + std::to_string(e.step())), std::string::npos) << what;
    EXPECT_NE(what.find("t = "), std::string::npos) << what;
    EXPECT_EQ(sink.ends, 1);
    EXPECT_EQ(sink.summary_.status, RunStatus::Failed);
    EXPECT_EQ(sink.summary_.steps, e.step() - 1);
    std::cout << "failure message: " << what << "\n";
  }
}

// Without contact (moving forces) nothing stops a non-finite load from entering the track: an
// infinite wheel load, from a load at rest, makes the state non-finite at the first step and the run
// must name the first non-finite DOF of the track.
TEST(DynamicRun, NonFiniteStateNamesTheDof) {
  model::Config config = testing::compact_config(40);
  config.vehicle.model = model::VehicleModel::MovingForce;
  config.vehicle.wheel_loads = {std::numeric_limits<double>::infinity()};
  config.vehicle.wheel_offsets = {0.0};
  config.contact.patch_length = 0.0;  // a point load: the automatic patch of an infinite load is refused
  config.analysis.start = model::StartState::Rest;
  config.time.duration = 0.2;
  const model::Track track(config);
  BandSolver band;
  RecordingSink sink;
  try {
    run_dynamic_analysis(config, track, band, sink);
    FAIL() << "expected NumericalFailure";
  } catch (const NumericalFailure& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("non-finite state at step " + std::to_string(e.step())), std::string::npos) << what;
    const bool names_dof = what.find("rail node") != std::string::npos ||
                           what.find("sleeper") != std::string::npos ||
                           what.find("ballast") != std::string::npos;
    EXPECT_TRUE(names_dof) << what;
    EXPECT_EQ(sink.summary_.status, RunStatus::Failed);
    std::cout << "failure message: " << what << "\n";
  }
}

// The three linear solvers factor the same matrix in different orders of arithmetic; the histories
// of a run with a dip (non-linear contact, loss of contact) agree to round-off. Tolerance 1e-9
// relative (forces to the static load, displacements to their maxima).
TEST(DynamicRun, BandCholmodAndFrontalGiveTheSameHistories) {
  model::Config config = testing::compact_config(40);
  config.time.duration = 0.03;
  testing::add_v_shape_ahead(config, 0.2, 0.6, 2e-3);
  const model::Track track(config);

  std::vector<RecordingSink> sinks(3);
  const model::SolverType types[3] = {model::SolverType::Band, model::SolverType::Cholmod,
                                      model::SolverType::Frontal};
  for (int k = 0; k < 3; ++k) {
    model::SolverParams params;
    params.type = types[k];
    const std::unique_ptr<LinearSolver> solver = make_linear_solver(params);
    run_dynamic_analysis(config, track, *solver, sinks[static_cast<std::size_t>(k)]);
  }
  const double p = sinks[0].layout_.static_wheel_load;
  double max_u = 0.0;
  bool lost_contact = false;
  for (const auto& s : sinks[0].steps) {
    max_u = std::max(max_u, std::abs(s.probe[kRailSupport].displacement));
    lost_contact = lost_contact || s.contact_force[0] == 0.0;
  }
  EXPECT_TRUE(lost_contact);
  for (int k = 1; k < 3; ++k) {
    const auto& other = sinks[static_cast<std::size_t>(k)];
    ASSERT_EQ(other.steps.size(), sinks[0].steps.size());
    double force = 0.0, vehicle = 0.0, rail = 0.0;
    for (std::size_t s = 0; s < other.steps.size(); ++s) {
      force = std::max(
          force, testing::max_difference(other.steps[s].contact_force, sinks[0].steps[s].contact_force));
      vehicle = std::max(vehicle, testing::max_difference(other.steps[s].vehicle_displacement,
                                                          sinks[0].steps[s].vehicle_displacement));
      for (int probe = 0; probe < kProbeCount; ++probe) {
        rail = std::max(rail, std::abs(other.steps[s].probe[probe].displacement -
                                       sinks[0].steps[s].probe[probe].displacement));
      }
    }
    EXPECT_LE(force, 1e-9 * p) << other.summary_.solver.name;
    EXPECT_LE(vehicle, 1e-9 * 1e-2) << other.summary_.solver.name;  // vehicle displacements ~1e-2 m
    EXPECT_LE(rail, 1e-9 * max_u) << other.summary_.solver.name;
    std::cout << other.summary_.solver.name << " vs band: force " << force / p << ", rail " << rail / max_u
              << " (relative)\n";
  }
}

// Snapshots (solver/results.hpp): the whole deflected track at step 0 and every
// output.snapshot_interval steps, none for interval 0. Each snapshot is the state recorded at its
// step: the rail at the probe sleeper's node equals that step's rail-support probe, the sleeper and
// ballast rows those probes, exactly (the same numbers).
TEST(DynamicRun, SnapshotsAtStepZeroAndEveryInterval) {
  model::Config config = testing::compact_config(40);
  config.time.duration = 0.01;  // 100 steps
  config.output.snapshot_interval = 30;
  const model::Track track(config);
  BandSolver band;
  RecordingSink sink;
  run_dynamic_analysis(config, track, band, sink);
  ASSERT_EQ(sink.snapshot_steps, (std::vector<std::int64_t>{0, 30, 60, 90}));
  const auto node = static_cast<std::size_t>(track.dofs().rail_node_of_sleeper(19));
  for (std::size_t k = 0; k < sink.snapshots.size(); ++k) {
    const TrackField& field = sink.snapshots[k];
    ASSERT_EQ(field.rail.size(), static_cast<std::size_t>(track.dofs().rail_nodes()));
    ASSERT_EQ(field.sleeper.size(), 40u);
    ASSERT_EQ(field.ballast.size(), 40u);
    const auto& step = sink.steps[static_cast<std::size_t>(sink.snapshot_steps[k])];
    EXPECT_EQ(sink.snapshot_times[k], step.time);
    EXPECT_EQ(field.rail[node], step.probe[kRailSupport].displacement);
    EXPECT_EQ(field.sleeper[19], step.probe[static_cast<int>(Probe::Sleeper)].displacement);
    EXPECT_EQ(field.ballast[19], step.probe[static_cast<int>(Probe::Ballast)].displacement);
  }
  EXPECT_GT(sink.snapshots[3].rail[node], 0.0);
  config.output.snapshot_interval = 0;
  BandSolver band2;
  RecordingSink none;
  run_dynamic_analysis(config, track, band2, none);
  EXPECT_TRUE(none.snapshots.empty());
}

/// The compact car with a hanging middle sleeper (gap in m), or the intact track (gap < 0).
RecordingSink run_hanging(double gap, double duration, double speed = 44.444,
                          std::optional<double> start = std::nullopt) {
  model::Config config = testing::compact_config(40);
  config.time.duration = duration;
  config.vehicle.speed = speed;
  config.vehicle.start_position = start;
  if (gap >= 0.0) testing::add_hanging_sleeper(config, 19, gap);
  return testing::record_run(config);
}

// A hanging sleeper with gap 0 is the intact sleeper as long as its ballast link is in compression:
// the link's spring and (while closed) its dashpot enter the same Newmark step as unilateral unknowns
// instead of through the factor, so the histories agree to the solver round-off and the Newton
// tolerance: bound 1e-9 relative (forces to the static load, displacements to their maxima). The
// intact link can also pull (where the rail lifts ahead of the bowl), which the unilateral one
// cannot, so the comparison stops at the first step the intact link is in tension (after it the two
// part). The car starts with its leading wheel 0.5 m before the sleeper: over the leading bogie's
// passage the link stays compressed (measured: all 1000 steps; agreement 1.4e-11).
TEST(DynamicRun, HangingSleeperWithNoGapIsTheIntactSleeperWhileCompressed) {
  const double start = 19 * 0.55 - 0.5;
  const RecordingSink intact = run_hanging(-1.0, 0.1, 44.444, start),
                      closed = run_hanging(0.0, 0.1, 44.444, start);
  ASSERT_EQ(intact.steps.size(), closed.steps.size());
  const double p = intact.layout_.static_wheel_load;
  double max_ballast = 0.0, max_u = 0.0;
  for (const auto& s : intact.steps) {
    max_ballast = std::max(max_ballast, std::abs(s.ballast_force));
    max_u = std::max(max_u, std::abs(s.probe[kRailSupport].displacement));
  }
  std::size_t compared = 0;
  double force = 0.0, ballast = 0.0, rail = 0.0;
  for (std::size_t s = 0; s < intact.steps.size(); ++s) {
    if (intact.steps[s].ballast_force < 0.0) break;
    force = std::max(force,
                     testing::max_difference(intact.steps[s].contact_force, closed.steps[s].contact_force));
    ballast = std::max(ballast, std::abs(intact.steps[s].ballast_force - closed.steps[s].ballast_force));
    rail = std::max(rail, std::abs(intact.steps[s].probe[kRailSupport].displacement -
                                   closed.steps[s].probe[kRailSupport].displacement));
    ++compared;
  }
  // The leading bogie (1.5 m wheelbase) has passed the sleeper by then: 2 m at 44.4 m/s, 450 steps.
  EXPECT_GT(compared, 450u);
  EXPECT_GT(max_ballast, 10e3);  // N: the link carried a good part of the wheel loads
  EXPECT_LE(force, 1e-9 * p);
  EXPECT_LE(ballast, 1e-9 * max_ballast);
  EXPECT_LE(rail, 1e-9 * max_u);
  std::cout << "gap 0 vs intact over " << compared << " steps in compression: force " << force / p
            << ", ballast force " << ballast / max_ballast << ", rail " << rail / max_u << " (relative)\n";
}

// A hanging sleeper whose gap never closes carries nothing; standing still its neighbours take its
// share. With the car standing over the middle sleeper's neighbourhood the static start itself must
// already be the static solution with the link open, and stay there (no transient): accelerations
// round-off, the link force exactly zero.
TEST(DynamicRun, HangingSleeperStaticStartStandingStill) {
  const RecordingSink open = run_hanging(5e-3, 0.01, 0.0), intact = run_hanging(-1.0, 0.01, 0.0);
  double max_acceleration = 0.0;
  for (const auto& s : open.steps) {
    EXPECT_EQ(s.ballast_force, 0.0);
    for (int k = 0; k < kProbeCount; ++k)
      max_acceleration = std::max(max_acceleration, std::abs(s.probe[k].acceleration));
  }
  EXPECT_LE(max_acceleration, 1e-6);  // m/s^2, as DynamicRun.StaticStartStandingStillHasNoTransient
  // The sleeper hangs: it goes down with the rail but its ballast mass does not follow.
  const auto& o = open.steps.front().probe;
  const auto& i = intact.steps.front().probe;
  EXPECT_GT(o[static_cast<int>(Probe::Sleeper)].displacement,
            i[static_cast<int>(Probe::Sleeper)].displacement);
  EXPECT_LT(o[static_cast<int>(Probe::Ballast)].displacement,
            i[static_cast<int>(Probe::Ballast)].displacement);
}

// The windowed step (solver.window_tolerance > 0, the default 1e-12) takes the unknowns' unit
// responses from UnitResponseCache -- solved once per rail node, kept where they exceed 1e-12 of
// their peak -- and solves only the free column each step; window_tolerance = 0 solves all
// 1 + unknowns columns every step. On a run with loss of contact (a 2 mm v-shape) and a hanging
// sleeper that closes, both must give the same histories to far below the 1e-9 the solvers are held
// to: the truncated tails are < 1e-12 of each response. Bound 1e-9 relative (forces to the static
// load, displacements to their maxima); measured ~1e-12.
TEST(DynamicRun, WindowedStepEqualsTheFullSolve) {
  model::Config config = testing::compact_config(40);
  config.time.duration = 0.05;
  testing::add_v_shape_ahead(config, 0.2, 0.6, 2e-3);
  testing::add_hanging_sleeper(config, 12, 0.2e-3);
  const model::Track track(config);
  RecordingSink full, windowed;
  DynamicTimings timings;
  {
    config.solver.window_tolerance = 0.0;
    BandSolver band;
    run_dynamic_analysis(config, track, band, full);
  }
  {
    config.solver.window_tolerance = 1e-12;
    BandSolver band;
    run_dynamic_analysis(config, track, band, windowed, {}, timings);
  }
  ASSERT_EQ(full.steps.size(), windowed.steps.size());
  const double p = full.layout_.static_wheel_load;
  double max_u = 0.0, force = 0.0, rail = 0.0;
  bool lost_contact = false;
  for (const auto& s : full.steps) {
    max_u = std::max(max_u, std::abs(s.probe[kRailSupport].displacement));
    lost_contact = lost_contact || s.contact_force[0] == 0.0;
  }
  for (std::size_t s = 0; s < full.steps.size(); ++s) {
    force = std::max(force,
                     testing::max_difference(full.steps[s].contact_force, windowed.steps[s].contact_force));
    rail = std::max(rail, std::abs(full.steps[s].probe[kRailSupport].displacement -
                                   windowed.steps[s].probe[kRailSupport].displacement));
  }
  EXPECT_TRUE(lost_contact);
  EXPECT_GT(timings.response_fills, 0);
  EXPECT_LT(timings.largest_window, track.dofs().size() / 2);  // windows are local
  EXPECT_LE(force, 1e-9 * p);
  EXPECT_LE(rail, 1e-9 * max_u);
  std::cout << "windowed vs full: force " << force / p << ", rail " << rail / max_u << " (relative); "
            << timings.response_fills << " node responses solved, largest window " << timings.largest_window
            << " of " << track.dofs().size() << " DOFs\n";
}

}  // namespace
}  // namespace dati::solver
