// The dynamic run: the train moving over the track, Newmark in time, the track's effective stiffness
// factorized once, the wheel-rail contacts and the unilateral ballast links of hanging sleepers
// solved exactly at every step on their unknowns. docs/dynamics.md derives the step.
#include "solver/dynamics/dynamic_run.hpp"
#include "solver/dynamics/support_peaks.hpp"
#include "solver/wall_clock.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "solver/dynamics/run_record.hpp"
#include "solver/dynamics/track_solve.hpp"
#include "solver/dynamics/train_side.hpp"

namespace dati::solver {

// ---- Construction: the wheels at t = 0, the static state, the two linear halves (the track's
// effective stiffness factorized here, once), the unit responses, the record, the strategies.

DynamicRun::DynamicRun(const RunPlan& plan, LinearSolver& solver, ResultSink& sink, const RunControl& control,
                       DynamicTimings& timings)
    : plan_(plan),
      solver_(solver),
      sink_(sink),
      control_(control),
      timings_(timings),
      run_start_(Clock::now()),
      wheels_(make_wheels()),
      static_state_(static_state()),
      track_(make_track_stepper()),
      reach_(measure_reach()),
      vehicles_(plan.train, *plan.integrator),
      unilateral_(plan.unknowns),
      kink_shape_(plan.track.element_length(0),
                  plan.track.rail_section().shear_flexibility / plan.track.rail_section().bending_stiffness,
                  plan.half_patch),
      kink_load_{track_.coefficients().mass, plan.integrator->relations().a1() - 1.0 / plan.dt,
                 plan.motion.speed} {
  timings_.window_reach = reach_;
  if (plan_.windowed && plan_.unknowns > 0) {
    responses_.emplace(plan_.track, solver_, track_.mass_and_damping(), plan_.config.solver.window_tolerance,
                       static_cast<int>(std::max<std::size_t>(64, 8 * plan_.wheels + 8)), reach_);
    for (const model::UnilateralSupport& link : plan_.links)
      responses_->add_link(link.sleeper_dof, link.ballast_dof);
  }
  for (std::size_t i = 0; i < plan_.wheel_unknowns; ++i)
    unilateral_.solver.law(static_cast<int>(i)) = UnilateralLaw::from(plan_.law);
  make_record();
  track_solve_ = make_track_solve(*this, responses_ ? &*responses_ : nullptr, *out_.envelopes,
                                  out_.summary.window, reach_);
  train_side_ = make_train_side(*this);
}

DynamicRun::~DynamicRun() = default;

WheelState DynamicRun::make_wheels() const {
  WheelState wheels;
  const std::size_t count = plan_.wheels;
  wheels.x.assign(count, 0.0);
  wheels.static_load.assign(count, 0.0);
  wheels.force.assign(count, 0.0);
  wheels.previous_force.assign(count, 0.0);
  wheels.rail.assign(count, 0.0);
  wheels.patches.resize(count);
  wheels.kinks.resize(count);
  wheels.kink_state.resize(count);
  for (std::size_t j = 0; j < count; ++j) {
    wheels.static_load[j] = plan_.train.wheels[j].static_load;
    wheels.x[j] = plan_.motion.leading_start - plan_.train.wheels[j].offset + plan_.motion.speed * 0.0;
    wheels.patches[j] = plan_.track.rail_patch(wheels.x[j], plan_.half_patch);
  }
  return wheels;
}

StaticTrackState DynamicRun::static_state() {
  // Static start: K u0 = sum_j B_j P_j with the links' static forces (factorization of K alone).
  if (plan_.config.analysis.start != model::StartState::Static) return {};
  const Clock::time_point start = Clock::now();
  StaticTrackState state =
      static_track_state(plan_.track, solver_, wheels_.patches, wheels_.static_load, plan_.links);
  timings_.factorize_seconds += seconds_since(start);
  return state;
}

TrackStepper DynamicRun::make_track_stepper() {
  // The windowed step solves the free column alone (the unknowns' responses are cached); the full
  // step 1 + unknowns columns. A static start's displacement becomes the stepper's (moved).
  const Clock::time_point start = Clock::now();
  TrackStepper stepper(plan_.track, solver_, *plan_.integrator,
                       plan_.windowed ? 0 : static_cast<int>(plan_.unknowns),
                       std::move(static_state_.displacement));
  timings_.factorize_seconds += seconds_since(start);
  return stepper;
}

DofIndex DynamicRun::measure_reach() {
  if (!plan_.windowed) return 0;
  const model::DofMap& dofs = plan_.track.dofs();
  const std::int64_t node =
      wheels_.x.empty() ? dofs.rail_nodes() / 2 : plan_.track.rail_element_at(wheels_.x.front());
  return response_reach(plan_.track, solver_, plan_.config.solver.window_tolerance, node);
}

void DynamicRun::make_record() {
  const model::Track& track = plan_.track;
  const model::DofMap& dofs = track.dofs();
  out_.layout = plan_.layout();
  out_.probes = make_probes(track, out_.layout);
  for (std::size_t l = 0; l < plan_.links.size(); ++l) {
    if (plan_.links[l].sleeper == out_.layout.probe_sleeper) out_.probe_link = static_cast<std::ptrdiff_t>(l);
  }
  out_.envelopes.emplace(dofs);
  out_.snapshot_interval = std::max<std::int64_t>(0, plan_.config.output.snapshot_interval);
  if (out_.snapshot_interval > 0) {
    out_.snapshot.rail.assign(static_cast<std::size_t>(dofs.rail_nodes()), 0.0);
    out_.snapshot.sleeper.assign(static_cast<std::size_t>(dofs.sleepers()), 0.0);
    out_.snapshot.ballast.assign(static_cast<std::size_t>(dofs.sleepers()), 0.0);
  }
  Maxima& maxima = out_.summary.maxima;
  maxima.wheel_rail_force_max = -std::numeric_limits<double>::infinity();
  maxima.wheel_rail_force_min = std::numeric_limits<double>::infinity();
  StepRecord& record = out_.record;
  record.wheel_position = wheels_.x;
  record.contact_force = wheels_.force;
  record.rail_deflection_at_wheel = wheels_.rail;
  record.vehicle_displacement = vehicles_.displacement();
  record.vehicle_velocity = vehicles_.velocity();
  record.vehicle_acceleration = vehicles_.acceleration();
  WindowSummary& window = out_.summary.window;
  window.windowed = plan_.windowed;
  if (window.windowed) {
    window.tolerance = plan_.config.solver.window_tolerance;
    window.reach_dofs = reach_;
  }
}

// ---- Start: the initial state, step 0 recorded, the first right-hand side.

void DynamicRun::start() {
  train_side_->start(*this);
  start_links();
  gather_wheel_forces();
  update_rail_at_wheels();
  // The state vectors hold the total track state between steps; only its massive part (total minus
  // the kinks) enters the predictors and the update. The initial state is total (a static start is
  // at rest: zero total velocity); its kink is that of the initial forces, moving with the train
  // (previous force = initial force: no rate).
  for (std::size_t j = 0; j < plan_.wheels; ++j)
    wheels_.kinks[j] = rail_kink(plan_.track, kink_shape_, wheels_.x[j]);
  wheels_.previous_force = wheels_.force;
  compute_kinks();
  sink_.begin(out_.layout);
  emit();
  timings_.setup_seconds = seconds_since(run_start_);
  apply_kinks(-1.0);
  track_.prepare();  // the first right-hand side from the massive state
  apply_kinks(1.0);
  add_previous_loads();
  track_solve_->begin();
  last_lap_ = Clock::now();
}

void DynamicRun::start_links() {
  // A static start's link forces; every link's opening in the initial state.
  const std::size_t first = plan_.wheel_unknowns;
  if (plan_.config.analysis.start == model::StartState::Static) {
    for (std::size_t l = 0; l < plan_.links.size(); ++l)
      unilateral_.force[first + l] = static_state_.link_forces[l];
  }
  const auto u = track_.displacement();
  for (std::size_t l = 0; l < plan_.links.size(); ++l) {
    const model::UnilateralSupport& link = plan_.links[l];
    unilateral_.delta[first + l] = u[static_cast<std::size_t>(link.sleeper_dof)] -
                                   u[static_cast<std::size_t>(link.ballast_dof)] - link.gap;
  }
}

// ---- The step.

bool DynamicRun::step() {
  if (over_ || step_ >= plan_.steps) return false;
  ++step_;
  time_ = static_cast<double>(step_) * plan_.dt;
  place_wheels(time_);
  assemble_loads();
  lap(timings_.rhs_seconds);
  solve_track();
  lap(timings_.solve_seconds);
  solve_contact();
  correct();
  lap(timings_.update_seconds);
  record();
  lap(timings_.output_seconds);
  return !over_ && step_ < plan_.steps;
}

void DynamicRun::lap(double& counter) {
  if (!control_.phase_timings) return;
  const Clock::time_point now = Clock::now();
  counter += std::chrono::duration<double>(now - last_lap_).count();
  last_lap_ = now;
}

void DynamicRun::place_wheels(double time) {
  for (std::size_t j = 0; j < plan_.wheels; ++j) {
    wheels_.x[j] = plan_.motion.leading_start - plan_.train.wheels[j].offset + plan_.motion.speed * time;
  }
  wheels_.previous_force = wheels_.force;
}

void DynamicRun::assemble_loads() {
  // Right-hand sides: the track's free response (built by the previous advance, or by prepare()
  // before the first step), then per wheel its patch load with its kink's inertia and damping and
  // the kink's rate term, per link its pair load.
  for (std::size_t j = 0; j < plan_.wheels; ++j) {
    wheels_.patches[j] = plan_.track.rail_patch(wheels_.x[j], plan_.half_patch);
    wheels_.kinks[j] = rail_kink(plan_.track, kink_shape_, wheels_.x[j]);
  }
  track_solve_->open_window();
  for (std::size_t j = 0; j < plan_.wheels; ++j) {
    train_side_->add_wheel_load(j, step_);
    const RailKink& kink = wheels_.kinks[j];
    for (std::size_t k = 0; k < static_cast<std::size_t>(kink.nodes); ++k) {
      track_.add_mass_damping_column(kink.dofs[k], 0.0, kink.shape[k] * wheels_.previous_force[j] / plan_.dt,
                                     0);
    }
  }
  track_solve_->add_link_loads();
}

void DynamicRun::add_wheel_column(std::size_t j, int column, double scale) {
  // The kink phi f with velocity v phi' f + phi (f - f_n) / dt is not the massive part's:
  // K^ u = ... + [a0 phi M + ((a1 - 1/dt) phi - v phi') C] f + phi f_n / dt C on its DOFs.
  const model::RailPatch& p = wheels_.patches[j];
  const RailKink& kink = wheels_.kinks[j];
  RhsMatrix& rhs = track_.rhs();
  for (int k = 0; k < p.terms; ++k) {
    rhs(p.dofs[static_cast<std::size_t>(k)], column) += p.weights[static_cast<std::size_t>(k)] * scale;
  }
  for (std::size_t k = 0; k < static_cast<std::size_t>(kink.nodes); ++k) {
    const double phi = kink.shape[k];
    track_.add_mass_damping_column(kink.dofs[k], kink_load_.mass * phi * scale,
                                   (kink_load_.damping * phi - kink_load_.speed * kink.slope[k]) * scale,
                                   column);
  }
}

void DynamicRun::solve_track() {
  track_solve_->solve();
}

void DynamicRun::solve_contact() {
  if (plan_.unknowns == 0) return;
  train_side_->prepare();
  set_compliance();
  set_link_laws();
  UnilateralState& s = unilateral_;
  ContactSolution solution;
  try {
    solution = s.solver.solve(s.compliance.data(), s.delta_free.data(), s.delta.data(), s.force.data());
  } catch (const std::runtime_error& e) {
    fail(describe_time() + ": " + e.what());
  }
  timings_.contact_iterations += solution.iterations;
  timings_.max_contact_iterations = std::max(timings_.max_contact_iterations, solution.iterations);
  timings_.max_contact_residual = std::max(timings_.max_contact_residual, solution.relative_residual);
  if (!solution.converged || !std::isfinite(solution.relative_residual)) contact_failure(solution);
  for (std::size_t j = 0; j < plan_.wheel_unknowns; ++j)
    timings_.wheel_steps_without_contact += s.force[j] == 0.0 ? 1 : 0;
  lap(timings_.contact_seconds);
  if (!train_side_->advance(s.force.data())) {
    const int dof = vehicles_.first_non_finite();
    fail("non-finite state at " + describe_time() + ": " + plan_.train.dof_name(dof));
  }
}

double DynamicRun::observe(std::size_t i, std::size_t column) const {
  // Unknown i's observation o_i (a wheel's patch mean B_i, a link's -(e_zs - e_zb)) of the solved
  // free column (column 0) or of unknown column - 1's unit response.
  const RhsMatrix& solved = track_.rhs();
  const auto value = [&](DofIndex d) {
    return column == 0 ? solved(d, 0) : track_solve_->unit_response(column - 1, d);
  };
  if (i < plan_.wheel_unknowns) return patch_sum(wheels_.patches[i], value);
  const model::UnilateralSupport& link = plan_.links[i - plan_.wheel_unknowns];
  return -(value(link.sleeper_dof) - value(link.ballast_dof));
}

void DynamicRun::set_compliance() {
  // delta = delta_free - A f. A wheel's compression: wheel - rail (patch mean) - irregularities; a
  // link's: its opening z_s - z_b - gap. A_ik = o_i G_k plus the cars' wheel compliance.
  const std::size_t n = plan_.unknowns, wheels = plan_.wheel_unknowns;
  for (std::size_t i = 0; i < n; ++i) {
    if (i < wheels) {
      const double x = wheels_.x[i];
      unilateral_.delta_free[i] = vehicles_.free_wheel_displacement(static_cast<int>(i)) - observe(i, 0) -
                                  plan_.profile.elevation(x) - plan_.wheel_defects.elevation(i, x);
    } else {
      unilateral_.delta_free[i] = -observe(i, 0) - plan_.links[i - wheels].gap;
    }
    for (std::size_t k = 0; k < n; ++k) {
      double a = i < wheels ? track_solve_->patch_response(k, wheels_.patches[i]) : observe(i, 1 + k);
      if (i == k && i < wheels) a += wheels_.patches[i].interior_compliance;
      if (i < wheels && k < wheels) a += vehicles_.wheel_compliance(static_cast<int>(i), static_cast<int>(k));
      unilateral_.compliance[i * n + k] = a;
    }
  }
}

void DynamicRun::set_link_laws() {
  // Each link's law in this step: its spring, and its dashpot if it was closed at t_n (Newmark's
  // velocity of the opening, f = K o + C o' = (K + a1 C) o - C (a1 o_n + a4 o'_n + a5 o''_n),
  // clipped at zero); a link that was open closes as a spring (its dashpot acts from the next step).
  const auto u = track_.displacement(), v = track_.velocity(), a = track_.acceleration();
  const Newmark& newmark = plan_.integrator->relations();
  const double a1 = newmark.a1(), a4 = newmark.a4(), a5 = newmark.a5();
  for (std::size_t l = 0; l < plan_.links.size(); ++l) {
    const model::UnilateralSupport& link = plan_.links[l];
    const auto s = static_cast<std::size_t>(link.sleeper_dof), b = static_cast<std::size_t>(link.ballast_dof);
    const double opening = u[s] - u[b] - link.gap;
    UnilateralLaw& law = unilateral_.solver.law(static_cast<int>(plan_.wheel_unknowns + l));
    law.kind = UnilateralLaw::Kind::Linear;
    if (opening > 0.0 && link.damping > 0.0) {
      law.coefficient = link.stiffness + a1 * link.damping;
      law.offset = link.damping * (a1 * opening + a4 * (v[s] - v[b]) + a5 * (a[s] - a[b]));
    } else {
      law.coefficient = link.stiffness;
      law.offset = 0.0;
    }
  }
}

void DynamicRun::contact_failure(const ContactSolution& solution) {
  // Names the unknown with the largest residual (allocating is fine on this way out).
  const std::size_t n = plan_.unknowns;
  UnilateralState& s = unilateral_;
  std::vector<double> residual(n);
  s.solver.residual(s.compliance.data(), s.delta_free.data(), s.delta.data(), residual.data());
  std::size_t worst = 0;
  for (std::size_t i = 1; i < n; ++i) {
    if (!(std::abs(residual[i]) <= std::abs(residual[worst]))) worst = i;
  }
  std::ostringstream what;
  what << "contact equations not converged at " << describe_time() << ": relative residual "
       << solution.relative_residual << " after " << solution.iterations << " Newton iterations (required "
       << ContactSolverOptions{}.required_residual << "); worst at ";
  if (worst < plan_.wheel_unknowns) {
    const model::Wheel& wheel = plan_.train.wheels[worst];
    what << "wheel " << worst << " (vehicle " << wheel.vehicle << " wheelset " << wheel.axle + 1
         << ", x = " << wheels_.x[worst] << " m, compression " << s.delta[worst] << " m)";
  } else {
    what << "the ballast link of hanging sleeper " << plan_.links[worst - plan_.wheel_unknowns].sleeper
         << " (opening " << s.delta[worst] << " m)";
  }
  fail(what.str());
}

void DynamicRun::correct() {
  // The update acts on the massive part: remove the old kink from the state and the new one from
  // the solution, update, then add the new kink.
  gather_wheel_forces();
  apply_kinks(-1.0);
  track_solve_->superpose(unilateral_.force);
  RhsMatrix& solved = track_.rhs();
  for (std::size_t j = 0; j < plan_.wheels; ++j) {
    const RailKink& kink = wheels_.kinks[j];
    for (std::size_t k = 0; k < static_cast<std::size_t>(kink.nodes); ++k)
      solved(kink.dofs[k], 0) -= kink.shape[k] * wheels_.force[j];
  }
  const bool finite = track_solve_->advance(unilateral_.force);
  compute_kinks();
  apply_kinks(1.0);
  track_solve_->close_window();
  if (!finite) {
    const DofIndex dof = track_.first_non_finite();
    fail("non-finite state at " + describe_time() + ": " + plan_.track.describe(dof));
  }
  add_previous_loads();
  update_rail_at_wheels();
}

void DynamicRun::add_previous_loads() {
  // Generalized-alpha: the next right-hand side += previous (F_n - K u_n - C v_n) with the total
  // state and the loads of t_n (wheel forces on their patches, link forces); Newmark: nothing.
  const double w = track_.coefficients().previous;
  if (w == 0.0) return;
  const DofRange live = track_solve_->live();
  track_.subtract_internal_forces(w, live.first, live.end);
  RhsMatrix& rhs = track_.rhs();
  for (std::size_t j = 0; j < plan_.wheels; ++j) {
    const model::RailPatch& p = wheels_.patches[j];
    const double f = w * wheels_.force[j];
    for (int k = 0; k < p.terms; ++k)
      rhs(p.dofs[static_cast<std::size_t>(k)], 0) += p.weights[static_cast<std::size_t>(k)] * f;
  }
  for (std::size_t l = 0; l < plan_.links.size(); ++l) {
    const double g = w * unilateral_.force[plan_.wheel_unknowns + l];
    rhs(plan_.links[l].sleeper_dof, 0) -= g;
    rhs(plan_.links[l].ballast_dof, 0) += g;
  }
}

void DynamicRun::record() {
  emit();
  if (control_.progress) control_.progress(step_, plan_.steps);
  if (control_.stop_requested != nullptr && control_.stop_requested->load()) {
    status_ = step_ < plan_.steps ? RunStatus::Interrupted : RunStatus::Completed;
    over_ = true;
  }
}

// ---- The parts of the step.

void DynamicRun::gather_wheel_forces() {
  for (std::size_t j = 0; j < plan_.wheels; ++j)
    wheels_.force[j] = train_side_->wheel_force(j, unilateral_.force);
}

void DynamicRun::update_rail_at_wheels() {
  // Rail deflection at each contact patch: B_j u + c_j f_j (the mean over the patch).
  const auto u = track_.displacement();
  for (std::size_t j = 0; j < plan_.wheels; ++j) {
    wheels_.rail[j] =
        patch_mean(wheels_.patches[j], u) + wheels_.patches[j].interior_compliance * wheels_.force[j];
  }
}

void DynamicRun::compute_kinks() {
  // kink_state := the kinks of `kinks` under the wheel forces.
  for (std::size_t j = 0; j < plan_.wheels; ++j) {
    KinkState& state = wheels_.kink_state[j];
    const RailKink& kink = wheels_.kinks[j];
    state.nodes = kink.nodes;
    const double rate = (wheels_.force[j] - wheels_.previous_force[j]) / plan_.dt;
    for (std::size_t k = 0; k < static_cast<std::size_t>(kink.nodes); ++k) {
      state.dofs[k] = kink.dofs[k];
      state.displacement[k] = kink.shape[k] * wheels_.force[j];
      state.velocity[k] = plan_.motion.speed * kink.slope[k] * wheels_.force[j] + kink.shape[k] * rate;
    }
  }
}

void DynamicRun::apply_kinks(double sign) {
  // state += sign * kink_state
  const auto u = track_.displacement();
  const auto v = track_.velocity();
  for (const KinkState& state : wheels_.kink_state) {
    for (std::size_t k = 0; k < static_cast<std::size_t>(state.nodes); ++k) {
      u[static_cast<std::size_t>(state.dofs[k])] += sign * state.displacement[k];
      v[static_cast<std::size_t>(state.dofs[k])] += sign * state.velocity[k];
    }
  }
}

void DynamicRun::emit() {
  // Probes, maxima, envelopes, the sink's step record and snapshot.
  const auto u = track_.displacement(), v = track_.velocity(), a = track_.acceleration();
  const model::Track& track = plan_.track;
  StepRecord& record = out_.record;
  Maxima& maxima = out_.summary.maxima;
  record.step = step_;
  record.time = time_;
  for (int k = 0; k < kProbeCount; ++k) {
    record.probe[k] = out_.probes[static_cast<std::size_t>(k)].read(u, v, a);
    update_max(maxima.probe[k], record.probe[k]);
  }
  const std::int64_t sleeper = out_.layout.probe_sleeper;
  record.pad_force = track.pad_force(sleeper, u.data(), v.data());
  record.ballast_force =
      out_.probe_link >= 0
          ? unilateral_.force[plan_.wheel_unknowns + static_cast<std::size_t>(out_.probe_link)]
          : track.ballast_force(sleeper, u.data(), v.data());
  maxima.rail_sleeper_force = std::max(maxima.rail_sleeper_force, std::abs(record.pad_force));
  maxima.sleeper_ballast_force = std::max(maxima.sleeper_ballast_force, std::abs(record.ballast_force));
  for (double f : wheels_.force) {
    maxima.wheel_rail_force_max = std::max(maxima.wheel_rail_force_max, f);
    maxima.wheel_rail_force_min = std::min(maxima.wheel_rail_force_min, f);
  }
  const DofRange live = track_solve_ ? track_solve_->live() : DofRange{0, track_.size()};
  out_.envelopes->update(u.data(), live.first, live.end);
  if (control_.support_peaks != nullptr)
    control_.support_peaks->update(u.data(), v.data(), live.first, live.end, wheels_.x);
  sink_.step(record);
  if (out_.snapshot_interval > 0 && step_ % out_.snapshot_interval == 0) write_snapshot(u);
}

void DynamicRun::write_snapshot(std::span<const double> u) {
  const model::DofMap& dofs = plan_.track.dofs();
  TrackField& snapshot = out_.snapshot;
  for (std::int64_t node = 0; node < dofs.rail_nodes(); ++node)
    snapshot.rail[static_cast<std::size_t>(node)] = u[static_cast<std::size_t>(dofs.rail_deflection(node))];
  for (std::int64_t i = 0; i < dofs.sleepers(); ++i) {
    snapshot.sleeper[static_cast<std::size_t>(i)] = u[static_cast<std::size_t>(dofs.sleeper(i))];
    snapshot.ballast[static_cast<std::size_t>(i)] = u[static_cast<std::size_t>(dofs.ballast(i))];
  }
  sink_.snapshot(step_, time_, snapshot);
}

// ---- The end.

RunSummary DynamicRun::finish() {
  timings_.steps = step_;
  if (responses_) {
    timings_.response_fills = responses_->fills();
    timings_.largest_window = responses_->largest_window();
  }
  return finish(status_, step_);
}

RunSummary DynamicRun::finish(RunStatus status, std::int64_t steps_done) {
  RunSummary& summary = out_.summary;
  Maxima& maxima = summary.maxima;
  track_solve_->summarize(summary.window);
  timings_.largest_step_window = summary.window.largest_dofs;
  timings_.mean_step_window = summary.window.mean_dofs;
  summary.status = status;
  summary.steps = steps_done;
  summary.solver = solver_.statistics();
  if (steps_done == 0 && !(maxima.wheel_rail_force_max > -std::numeric_limits<double>::infinity())) {
    maxima.wheel_rail_force_max = maxima.wheel_rail_force_min = 0.0;
  }
  sink_.envelopes(out_.envelopes->envelopes());
  summary.wall_seconds = seconds_since(run_start_);
  sink_.end(summary);
  return summary;
}

void DynamicRun::fail(const std::string& what) {
  finish(RunStatus::Failed, step_ - 1);
  throw NumericalFailure(what, step_, time_);
}

std::string DynamicRun::describe_time() const {
  std::ostringstream text;
  text << "step " << step_ << " (t = " << time_ << " s)";
  return text.str();
}

}  // namespace dati::solver
