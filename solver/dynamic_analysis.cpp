// The dynamic run: the train moving over the track, Newmark in time, the track's effective stiffness
// factorized once, the wheel-rail contact solved exactly at every step on the contact unknowns.
// docs/dynamics.md derives the step; solver/dynamic_analysis.hpp states the sink protocol.
#include "solver/dynamic_analysis.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

#include "model/contact.hpp"
#include "model/irregularity.hpp"
#include "model/train.hpp"
#include "model/vehicle.hpp"
#include "solver/contact_solver.hpp"
#include "solver/dynamic_system.hpp"
#include "solver/newmark.hpp"

namespace dati::solver {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

/// Accumulates the wall time of one phase into a counter.
class PhaseTimer {
 public:
  PhaseTimer() : last_(Clock::now()) {}
  void lap(double& counter) {
    const Clock::time_point now = Clock::now();
    counter += std::chrono::duration<double>(now - last_).count();
    last_ = now;
  }

 private:
  Clock::time_point last_;
};

/// Max/min over time of every rail node deflection, sleeper and ballast displacement, updated in
/// place (indices and rows allocated once).
class EnvelopeTracker {
 public:
  explicit EnvelopeTracker(const model::DofMap& dofs) {
    const std::int64_t nodes = dofs.rail_nodes(), sleepers = dofs.sleepers();
    for (std::int64_t node = 0; node < nodes; ++node) rail_.push_back(dofs.rail_deflection(node));
    for (std::int64_t i = 0; i < sleepers; ++i) {
      sleeper_.push_back(dofs.sleeper(i));
      ballast_.push_back(dofs.ballast(i));
    }
    const double inf = std::numeric_limits<double>::infinity();
    for (auto* field : {&envelopes_.max, &envelopes_.min}) {
      const double start = field == &envelopes_.max ? -inf : inf;
      field->rail.assign(rail_.size(), start);
      field->sleeper.assign(sleeper_.size(), start);
      field->ballast.assign(ballast_.size(), start);
    }
  }
  void update(const double* u) {
    update(rail_, u, envelopes_.max.rail, envelopes_.min.rail);
    update(sleeper_, u, envelopes_.max.sleeper, envelopes_.min.sleeper);
    update(ballast_, u, envelopes_.max.ballast, envelopes_.min.ballast);
  }
  const Envelopes& envelopes() const { return envelopes_; }

 private:
  static void update(const std::vector<DofIndex>& dofs, const double* u, std::vector<double>& max,
                     std::vector<double>& min) {
    for (std::size_t k = 0; k < dofs.size(); ++k) {
      const double value = u[dofs[k]];
      max[k] = std::max(max[k], value);
      min[k] = std::min(min[k], value);
    }
  }
  std::vector<DofIndex> rail_, sleeper_, ballast_;
  Envelopes envelopes_;
};

void update_max(ProbeValue& max, const ProbeValue& value) {
  max.displacement = std::max(max.displacement, std::abs(value.displacement));
  max.velocity = std::max(max.velocity, std::abs(value.velocity));
  max.acceleration = std::max(max.acceleration, std::abs(value.acceleration));
}

/// A point probe of the track: sum_k weights[k] * state[dofs[k]] for d, v, a.
struct PointProbe {
  std::array<DofIndex, 4> dofs{};
  std::array<double, 4> weights{};
  int terms = 0;
  ProbeValue read(std::span<const double> u, std::span<const double> v, std::span<const double> a) const {
    ProbeValue value;
    for (int k = 0; k < terms; ++k) {
      const auto dof = static_cast<std::size_t>(dofs[static_cast<std::size_t>(k)]);
      const double w = weights[static_cast<std::size_t>(k)];
      value.displacement += w * u[dof];
      value.velocity += w * v[dof];
      value.acceleration += w * a[dof];
    }
    return value;
  }
};

PointProbe single_dof_probe(DofIndex dof) {
  PointProbe probe;
  probe.dofs[0] = dof;
  probe.weights[0] = 1.0;
  probe.terms = 1;
  return probe;
}

/// start = static, half cars: each wheel on the statically deflected rail (u0, with the loaded
/// element's interior compliance) plus r(x) plus the static compression (P/C_H)^(2/3); the car bodies
/// in static equilibrium on those wheel heights; contact state delta0, P. Velocities and
/// accelerations stay zero (static equilibrium: M a = F - K u = 0).
void set_static_start(const model::Track& track, const model::TrainModel& train, const model::ContactLaw& law,
                      const model::IrregularityProfile& profile, std::span<const double> wheel_x,
                      std::span<const double> static_u, VehicleStepper& vehicles, std::span<double> delta,
                      std::span<double> force) {
  std::vector<double> wheel_z(train.wheels.size());
  for (std::size_t j = 0; j < train.wheels.size(); ++j) {
    const double load = train.wheels[j].static_load;
    const model::RailPoint p = track.rail_point(wheel_x[j]);
    double rail = p.interior_compliance * load;
    for (std::size_t k = 0; k < 4; ++k) rail += p.weights[k] * static_u[static_cast<std::size_t>(p.dofs[k])];
    delta[j] = law.compression(load);
    force[j] = load;
    wheel_z[j] = rail + profile.elevation(wheel_x[j]) + delta[j];
  }
  for (int v = 0; v < train.vehicles; ++v) {
    std::array<double, 4> z{};
    for (std::size_t axle = 0; axle < 4; ++axle) z[axle] = wheel_z[static_cast<std::size_t>(4 * v) + axle];
    const model::HalfCarVector q = model::static_state(train.car, z);
    std::copy(q.data(), q.data() + model::kHalfCarDofs,
              vehicles.displacement().begin() + static_cast<std::ptrdiff_t>(model::kHalfCarDofs * v));
  }
}

/// start = rest, half cars: the unstrained car touching the undeformed rail (delta = 0, f = 0),
/// gravity on; the consistent acceleration M^-1 (F_gravity - K q) is g on every translational DOF.
void set_rest_start(const model::TrainModel& train, const model::IrregularityProfile& profile,
                    std::span<const double> wheel_x, VehicleStepper& vehicles) {
  for (int v = 0; v < train.vehicles; ++v) {
    std::array<double, 4> z{};
    for (std::size_t axle = 0; axle < 4; ++axle)
      z[axle] = profile.elevation(wheel_x[static_cast<std::size_t>(4 * v) + axle]);
    const model::HalfCarVector q = model::unstrained_state(train.car, z);
    const model::HalfCarVector a = train.car.mass.diagonal().cwiseInverse().cwiseProduct(
        train.car.gravity_load - train.car.stiffness * q);
    const auto offset = static_cast<std::ptrdiff_t>(model::kHalfCarDofs * v);
    std::copy(q.data(), q.data() + model::kHalfCarDofs, vehicles.displacement().begin() + offset);
    std::copy(a.data(), a.data() + model::kHalfCarDofs, vehicles.acceleration().begin() + offset);
  }
}

RunLayout make_layout(const model::Track& track, const model::TrainModel& train, double dt,
                      std::int64_t steps) {
  const model::DofMap& dofs = track.dofs();
  RunLayout layout;
  layout.analysis = model::AnalysisType::Dynamic;
  layout.dofs = dofs.size();
  for (std::int64_t node = 0; node < dofs.rail_nodes(); ++node)
    layout.rail_node_x.push_back(track.rail_node_x(node));
  for (std::int64_t i = 0; i < dofs.sleepers(); ++i) layout.sleeper_x.push_back(track.sleeper_x(i));
  layout.wheels = static_cast<int>(train.wheels.size());
  layout.vehicle_dofs = train.dofs();
  layout.vehicle_dof_names = train.dof_names();
  layout.probe_sleeper = track.middle_sleeper();
  layout.probe_midspan_x = track.sleeper_x(layout.probe_sleeper) + 0.5 * track.sleeper_spacing();
  layout.time_step = dt;
  layout.steps = steps;
  double load_sum = 0.0;
  for (const model::Wheel& wheel : train.wheels) load_sum += wheel.static_load;
  layout.static_wheel_load = train.wheels.empty() ? 0.0 : load_sum / static_cast<double>(train.wheels.size());
  return layout;
}

/// The paper's four probes (results.hpp order): rail at mid-bay after the middle sleeper
/// (interpolated), rail over it, the sleeper, its ballast.
std::array<PointProbe, kProbeCount> make_probes(const model::Track& track, const RunLayout& layout) {
  const model::DofMap& dofs = track.dofs();
  std::array<PointProbe, kProbeCount> probes;
  const model::RailPoint mid = track.rail_point(layout.probe_midspan_x);
  PointProbe& midspan = probes[static_cast<std::size_t>(Probe::RailMidspan)];
  for (std::size_t k = 0; k < 4; ++k) {
    if (mid.weights[k] == 0.0) continue;
    midspan.dofs[static_cast<std::size_t>(midspan.terms)] = mid.dofs[k];
    midspan.weights[static_cast<std::size_t>(midspan.terms)] = mid.weights[k];
    ++midspan.terms;
  }
  probes[static_cast<std::size_t>(Probe::RailSupport)] =
      single_dof_probe(dofs.rail_deflection(dofs.rail_node_of_sleeper(layout.probe_sleeper)));
  probes[static_cast<std::size_t>(Probe::Sleeper)] = single_dof_probe(dofs.sleeper(layout.probe_sleeper));
  probes[static_cast<std::size_t>(Probe::Ballast)] = single_dof_probe(dofs.ballast(layout.probe_sleeper));
  return probes;
}

/// The massless rail kink of one wheel (docs/dynamics.md, section 5). A point load on a shear-flexible
/// rail kinks the deflection line under it (slope jump f / kappa G A); as the load crosses a rail
/// node the node's material velocity jumps by -v f / kappa G A, which a continuum point of rail does
/// without any force but a node of mass ~ rho A L could only do with an impulse from the contact. So
/// the node's share of the kink is carried without inertia, like the loaded element's interior:
/// u = u_massive + sum_k phi_k(x) f e_k on the w DOFs of the loaded element's two nodes, with
///   phi_left = L (1 - xi)^2 / (4 kappa G A),   phi_right = L xi^2 / (4 kappa G A),
/// continuous with continuous slope everywhere except at the node under the load, where the slope
/// jumps by exactly the exact static kink -1 / kappa G A. Only u_massive carries the Newmark inertia
/// and damping predictors; the unit-load column of the wheel is N^T + sum_k [a0 phi_k M + ((a1 -
/// 1/dt) phi_k - v phi_k') C] e_k, and the free column gets sum_k phi_k f_n / dt C e_k (the kink's
/// velocity d(phi f)/dt with f' = (f_{n+1} - f_n) / dt). Zero for an Euler-Bernoulli rail.
struct RailKink {
  std::array<DofIndex, 2> dofs{};  ///< w of the loaded element's left and right node
  std::array<double, 2> shape{};   ///< phi_k, m/N
  std::array<double, 2> slope{};   ///< d phi_k / d x (x the wheel's contact point), 1/N
};

RailKink rail_kink(const model::Track& track, const model::RailPoint& point) {
  const model::BeamSection& section = track.rail_element_section(point.element);
  const double shear = section.shear_flexibility / section.bending_stiffness;  // 1 / kappa G A, 1/N
  const double length = track.element_length();
  const double xi = point.xi;
  RailKink kink;
  kink.dofs = {point.dofs[0], point.dofs[2]};
  kink.shape = {0.25 * length * shear * (1.0 - xi) * (1.0 - xi), 0.25 * length * shear * xi * xi};
  kink.slope = {-0.5 * shear * (1.0 - xi), 0.5 * shear * xi};
  return kink;
}

/// The kink part of the track state, (dof, displacement, velocity) per wheel and node, as last
/// added to the state vectors.
struct KinkState {
  std::array<DofIndex, 2> dofs{};
  std::array<double, 2> displacement{};  ///< m
  std::array<double, 2> velocity{};      ///< m/s
};

std::string describe_time(std::int64_t step, double time) {
  std::ostringstream text;
  text << "step " << step << " (t = " << time << " s)";
  return text.str();
}

}  // namespace

RunSummary run_dynamic_analysis(const model::Config& config, const model::Track& track, LinearSolver& solver,
                                ResultSink& sink, const RunControl& control) {
  DynamicTimings timings;
  return run_dynamic_analysis(config, track, solver, sink, control, timings);
}

RunSummary run_dynamic_analysis(const model::Config& config, const model::Track& track, LinearSolver& solver,
                                ResultSink& sink, const RunControl& control, DynamicTimings& timings) {
  const Clock::time_point run_start = Clock::now();
  timings = DynamicTimings{};

  // ---- Set up: train, motion, contact law, irregularities, integrator.
  const model::TrainModel train = model::make_train(config.vehicle);
  const model::TrainMotion motion = model::train_motion(config, train.wheels);
  const model::ContactLaw law = model::make_contact_law(config.contact);
  const model::IrregularityProfile profile = model::make_irregularity_profile(config.irregularities);
  const Newmark newmark(config.time.step, config.time.newmark_beta, config.time.newmark_gamma);
  const double dt = newmark.time_step();
  const auto steps = static_cast<std::int64_t>(std::floor(motion.duration / dt + 1e-9));
  const bool half_car = train.vehicles > 0;
  const int wheels = static_cast<int>(train.wheels.size());
  const auto wheel_count = static_cast<std::size_t>(wheels);
  const model::DofMap& dofs = track.dofs();

  std::vector<double> wheel_x(wheel_count), static_load(wheel_count);
  const auto place_wheels = [&](double t) {
    for (std::size_t j = 0; j < wheel_count; ++j) {
      wheel_x[j] = motion.leading_start - train.wheels[j].offset + motion.speed * t;
    }
  };
  for (std::size_t j = 0; j < wheel_count; ++j) static_load[j] = train.wheels[j].static_load;
  place_wheels(0.0);

  // ---- Static start: K u0 = sum_j N_j P_j (factorization of K alone).
  std::vector<double> static_u;
  if (config.analysis.start == model::StartState::Static) {
    const Clock::time_point start = Clock::now();
    static_u = static_track_deflection(track, solver, wheel_x, static_load);
    timings.factorize_seconds += seconds_since(start);
  }

  // ---- The two linear halves; the track's effective stiffness is factorized here, once.
  const Clock::time_point factorize_start = Clock::now();
  TrackStepper track_stepper(track, solver, newmark, half_car ? wheels : 0);
  timings.factorize_seconds += seconds_since(factorize_start);
  VehicleStepper vehicles(train, newmark);
  ContactSolver contact(law, half_car ? wheels : 0);

  // Contact state: compressions delta (m) and forces f (N, on the rail downward, on the wheel up).
  std::vector<double> delta(wheel_count, 0.0), force(wheel_count, 0.0);
  std::vector<double> delta_free(wheel_count, 0.0), compliance(wheel_count * wheel_count, 0.0);
  std::vector<model::RailPoint> points(wheel_count);
  for (std::size_t j = 0; j < wheel_count; ++j) points[j] = track.rail_point(wheel_x[j]);
  // Rail deflection at each contact point: N_j u + c_j f_j (interior compliance of the loaded element).
  std::vector<double> rail_at_wheel(wheel_count, 0.0);
  const auto update_rail_at_wheels = [&]() {
    const auto u = track_stepper.displacement();
    for (std::size_t j = 0; j < wheel_count; ++j) {
      const model::RailPoint& p = points[j];
      double rail = p.interior_compliance * force[j];
      for (std::size_t k = 0; k < 4; ++k) rail += p.weights[k] * u[static_cast<std::size_t>(p.dofs[k])];
      rail_at_wheel[j] = rail;
    }
  };

  // ---- Initial state.
  if (config.analysis.start == model::StartState::Static) {
    std::copy(static_u.begin(), static_u.end(), track_stepper.displacement().begin());
    if (half_car) set_static_start(track, train, law, profile, wheel_x, static_u, vehicles, delta, force);
  } else if (half_car) {
    set_rest_start(train, profile, wheel_x, vehicles);
  }
  if (!half_car) {
    for (std::size_t j = 0; j < wheel_count; ++j) force[j] = static_load[j];  // moving forces: always on
  }
  update_rail_at_wheels();

  // ---- Layout, probes, envelopes.
  const RunLayout layout = make_layout(track, train, dt, steps);
  const std::array<PointProbe, kProbeCount> probes = make_probes(track, layout);
  EnvelopeTracker envelopes(dofs);
  RunSummary summary;
  Maxima& maxima = summary.maxima;
  maxima.wheel_rail_force_max = -std::numeric_limits<double>::infinity();
  maxima.wheel_rail_force_min = std::numeric_limits<double>::infinity();

  StepRecord record;
  record.wheel_position = wheel_x;
  record.contact_force = force;
  record.rail_deflection_at_wheel = rail_at_wheel;
  record.vehicle_displacement = vehicles.displacement();
  record.vehicle_velocity = vehicles.velocity();
  record.vehicle_acceleration = vehicles.acceleration();
  const auto emit = [&](std::int64_t step, double time) {
    const auto u = track_stepper.displacement(), v = track_stepper.velocity(),
               a = track_stepper.acceleration();
    record.step = step;
    record.time = time;
    for (int k = 0; k < kProbeCount; ++k) {
      record.probe[k] = probes[static_cast<std::size_t>(k)].read(u, v, a);
      update_max(maxima.probe[k], record.probe[k]);
    }
    record.pad_force = track.pad_force(layout.probe_sleeper, u.data(), v.data());
    record.ballast_force = track.ballast_force(layout.probe_sleeper, u.data(), v.data());
    maxima.rail_sleeper_force = std::max(maxima.rail_sleeper_force, std::abs(record.pad_force));
    maxima.sleeper_ballast_force = std::max(maxima.sleeper_ballast_force, std::abs(record.ballast_force));
    for (double f : force) {
      maxima.wheel_rail_force_max = std::max(maxima.wheel_rail_force_max, f);
      maxima.wheel_rail_force_min = std::min(maxima.wheel_rail_force_min, f);
    }
    envelopes.update(u.data());
    sink.step(record);
  };
  const auto finish = [&](RunStatus status, std::int64_t steps_done) {
    summary.status = status;
    summary.steps = steps_done;
    summary.solver = solver.statistics();
    if (steps_done == 0 && !(maxima.wheel_rail_force_max > -std::numeric_limits<double>::infinity())) {
      maxima.wheel_rail_force_max = maxima.wheel_rail_force_min = 0.0;
    }
    sink.envelopes(envelopes.envelopes());
    summary.wall_seconds = seconds_since(run_start);
    sink.end(summary);
  };
  const auto fail = [&](std::int64_t step, double time, const std::string& what) {
    finish(RunStatus::Failed, step - 1);
    throw NumericalFailure(what, step, time);
  };

  sink.begin(layout);
  emit(0, 0.0);
  timings.setup_seconds = seconds_since(run_start);

  // ---- Time loop. The state vectors hold the total track state between steps; only its massive
  // part (total minus the wheels' rail kinks) enters the Newmark predictors and update.
  const double speed = motion.speed;
  std::vector<RailKink> kinks(wheel_count);
  std::vector<KinkState> kink_state(wheel_count);
  std::vector<double> previous_force(wheel_count, 0.0);
  // kink_state := the kinks of `kinks` under the current forces; force_before: the forces one step
  // earlier (for the kink's velocity).
  const auto compute_kinks = [&](const std::vector<double>& force_before) {
    for (std::size_t j = 0; j < wheel_count; ++j) {
      for (std::size_t k = 0; k < 2; ++k) {
        kink_state[j].dofs[k] = kinks[j].dofs[k];
        kink_state[j].displacement[k] = kinks[j].shape[k] * force[j];
        kink_state[j].velocity[k] =
            speed * kinks[j].slope[k] * force[j] + kinks[j].shape[k] * (force[j] - force_before[j]) / dt;
      }
    }
  };
  // state += sign * kink_state.
  const auto apply_kinks = [&](double sign) {
    const auto u = track_stepper.displacement();
    const auto v = track_stepper.velocity();
    for (const KinkState& state : kink_state) {
      for (std::size_t k = 0; k < 2; ++k) {
        u[static_cast<std::size_t>(state.dofs[k])] += sign * state.displacement[k];
        v[static_cast<std::size_t>(state.dofs[k])] += sign * state.velocity[k];
      }
    }
  };
  for (std::size_t j = 0; j < wheel_count; ++j) kinks[j] = rail_kink(track, points[j]);
  // The initial state is total (a static start is at rest: zero total velocity); its kink is that of
  // the initial forces, moving with the train.
  compute_kinks(force);
  apply_kinks(-1.0);
  track_stepper.prepare();  // the first right-hand side from the massive state
  apply_kinks(1.0);
  PhaseTimer timer;
  std::int64_t step = 0;
  RunStatus status = RunStatus::Completed;
  while (step < steps) {
    ++step;
    const double time = static_cast<double>(step) * dt;
    place_wheels(time);

    // Right-hand sides: the track's free response (built by the previous advance, or by prepare()
    // before the first step) and the unit loads at the contact points.
    for (std::size_t j = 0; j < wheel_count; ++j) {
      previous_force[j] = force[j];
      points[j] = track.rail_point(wheel_x[j]);
      kinks[j] = rail_kink(track, points[j]);
      const model::RailPoint& p = points[j];
      const Eigen::Index column = half_car ? static_cast<Eigen::Index>(1 + j) : 0;
      const double scale = half_car ? 1.0 : static_load[j];
      RhsMatrix& rhs = track_stepper.rhs();
      for (std::size_t k = 0; k < 4; ++k) rhs(p.dofs[k], column) += p.weights[k] * scale;
      // The rail kink's inertia and damping (RailKink): its displacement phi f and velocity
      // v phi' f + phi (f - f_n) / dt are not the massive part's.
      for (std::size_t k = 0; k < 2; ++k) {
        const double phi = kinks[j].shape[k];
        if (phi == 0.0) continue;
        track_stepper.add_mass_damping_column(
            kinks[j].dofs[k], newmark.a0() * phi * scale,
            ((newmark.a1() - 1.0 / dt) * phi - speed * kinks[j].slope[k]) * scale, static_cast<int>(column));
        track_stepper.add_mass_damping_column(kinks[j].dofs[k], 0.0, phi * force[j] / dt, 0);
      }
    }
    timer.lap(timings.rhs_seconds);

    track_stepper.solve();
    timer.lap(timings.solve_seconds);

    if (half_car) {
      // Contact: delta = delta_free - A f with A = rail compliance at the contact points (N_i G_j,
      // plus the loaded element's interior compliance on the diagonal) + wheel compliance.
      vehicles.prepare();
      const RhsMatrix& rhs = track_stepper.rhs();
      for (std::size_t i = 0; i < wheel_count; ++i) {
        const model::RailPoint& p = points[i];
        double rail_free = 0.0;
        for (std::size_t k = 0; k < 4; ++k) rail_free += p.weights[k] * rhs(p.dofs[k], 0);
        delta_free[i] =
            vehicles.free_wheel_displacement(static_cast<int>(i)) - rail_free - profile.elevation(wheel_x[i]);
        for (std::size_t j = 0; j < wheel_count; ++j) {
          double a = 0.0;
          for (std::size_t k = 0; k < 4; ++k)
            a += p.weights[k] * rhs(p.dofs[k], static_cast<Eigen::Index>(1 + j));
          if (i == j) a += p.interior_compliance;
          compliance[i * wheel_count + j] =
              a + vehicles.wheel_compliance(static_cast<int>(i), static_cast<int>(j));
        }
      }
      // Symmetrize: N_i G_j and N_j G_i agree to round-off of the solve.
      for (std::size_t i = 0; i < wheel_count; ++i) {
        for (std::size_t j = 0; j < i; ++j) {
          const double mean = 0.5 * (compliance[i * wheel_count + j] + compliance[j * wheel_count + i]);
          compliance[i * wheel_count + j] = compliance[j * wheel_count + i] = mean;
        }
      }
      ContactSolution solution;
      try {
        solution = contact.solve(compliance.data(), delta_free.data(), delta.data(), force.data());
      } catch (const std::runtime_error& e) {
        fail(step, time, describe_time(step, time) + ": " + e.what());
      }
      timings.contact_iterations += solution.iterations;
      timings.max_contact_iterations = std::max(timings.max_contact_iterations, solution.iterations);
      timings.max_contact_residual = std::max(timings.max_contact_residual, solution.relative_residual);
      if (!solution.converged || !std::isfinite(solution.relative_residual)) {
        // Name the wheel with the largest residual (allocating is fine on this way out).
        std::vector<double> residual(wheel_count);
        contact.residual(compliance.data(), delta_free.data(), delta.data(), residual.data());
        std::size_t worst = 0;
        for (std::size_t j = 1; j < wheel_count; ++j) {
          if (!(std::abs(residual[j]) <= std::abs(residual[worst]))) worst = j;
        }
        const model::Wheel& wheel = train.wheels[worst];
        std::ostringstream what;
        what << "contact equations not converged at " << describe_time(step, time) << ": relative residual "
             << solution.relative_residual << " after " << solution.iterations
             << " Newton iterations (required " << ContactSolverOptions{}.required_residual
             << "); worst at wheel " << worst << " (vehicle " << wheel.vehicle << " wheelset "
             << wheel.axle + 1 << ", x = " << wheel_x[worst] << " m, compression " << delta[worst] << " m)";
        fail(step, time, what.str());
      }
      for (double f : force) timings.wheel_steps_without_contact += f == 0.0 ? 1 : 0;
      timer.lap(timings.contact_seconds);
      if (!vehicles.advance(force.data())) {
        const int dof = vehicles.first_non_finite();
        fail(step, time, "non-finite state at " + describe_time(step, time) + ": " + train.dof_name(dof));
      }
    }
    // The Newmark update acts on the massive part: remove the old kink from the state and the new one
    // from the solution, update, then add the new kink.
    apply_kinks(-1.0);
    {
      RhsMatrix& solved = track_stepper.rhs();
      for (std::size_t j = 0; j < wheel_count; ++j) {
        for (std::size_t k = 0; k < 2; ++k) solved(kinks[j].dofs[k], 0) -= kinks[j].shape[k] * force[j];
      }
    }
    const bool finite = track_stepper.advance(half_car ? force.data() : nullptr);
    compute_kinks(previous_force);
    apply_kinks(1.0);
    if (!finite) {
      const DofIndex dof = track_stepper.first_non_finite();
      fail(step, time,
           "non-finite state at " + describe_time(step, time) + ": " +
               dofs.describe(dof, track.sleeper_spacing()));
    }
    update_rail_at_wheels();
    timer.lap(timings.update_seconds);

    emit(step, time);
    timer.lap(timings.output_seconds);
    if (control.progress) control.progress(step, steps);
    if (control.stop_requested != nullptr && control.stop_requested->load()) {
      status = step < steps ? RunStatus::Interrupted : RunStatus::Completed;
      break;
    }
  }
  timings.steps = step;
  finish(status, step);
  return summary;
}

}  // namespace dati::solver
