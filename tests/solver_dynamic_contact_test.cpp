// The per-step contact solve: the Newton solver on the contact unknowns, the whole per-step
// decomposition against a brute-force monolithic Newton on all DOFs of a tiny model, and loss and
// recovery of contact over a deep dip.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "model/contact.hpp"
#include "model/input_rules.hpp"
#include "model/irregularity.hpp"
#include "model/train.hpp"
#include "model/vehicle.hpp"
#include "model/wheel_defects.hpp"
#include "solver/band_solver.hpp"
#include "solver/contact_solver.hpp"
#include "solver/dynamic_analysis.hpp"
#include "solver_dynamic_testing.hpp"

namespace dati::solver {
namespace {

using testing::RecordingSink;

// A compliance of the size met in a run: rail ~3e-10 m/N on the diagonal (effective stiffness of a
// 1e-4 s step), weak coupling between wheels, SPD by construction.
Eigen::MatrixXd random_compliance(int n, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  Eigen::MatrixXd b(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) b(i, j) = uniform(random);
  }
  return 3e-10 * (Eigen::MatrixXd::Identity(n, n) + 0.1 * b * b.transpose());
}

// Linear springs with every wheel in contact: delta solves (I + K_H A) delta = delta_free exactly.
// Newton on a linear system converges in one step to round-off (relative 1e-13 of the solution
// for a matrix of condition ~2).
TEST(ContactSolver, LinearLawMatchesTheLinearSolve) {
  const int n = 4;
  const model::ContactLaw law(model::ContactModel::Linear, 2.4e8);
  const Eigen::MatrixXd a = random_compliance(n, 1);
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> a_row = a;
  const Eigen::VectorXd delta_free = Eigen::VectorXd::Constant(n, 2e-4);
  const Eigen::VectorXd expected = (Eigen::MatrixXd::Identity(n, n) + 2.4e8 * a).lu().solve(delta_free);
  ASSERT_TRUE((expected.array() > 0).all());
  ContactSolver solver(law, n);
  Eigen::VectorXd delta = Eigen::VectorXd::Zero(n), force(n);
  const ContactSolution s = solver.solve(a_row.data(), delta_free.data(), delta.data(), force.data());
  EXPECT_TRUE(s.converged);
  EXPECT_LE((delta - expected).norm(), 1e-13 * expected.norm());
  EXPECT_LE((force - 2.4e8 * expected).norm(), 1e-13 * 2.4e8 * expected.norm());
}

// Hertz, with two wheels pressed and two lifted: the residual reaches the target, the lifted
// wheels carry exactly zero force, and the result does not depend on the initial guess (the merit
// function is strictly convex: a far guess must converge to the same point).
TEST(ContactSolver, HertzWithLossOfContactFromAnyGuess) {
  const int n = 4;
  const model::ContactLaw law(model::ContactModel::Hertz, 8.6e10);
  const Eigen::MatrixXd a = random_compliance(n, 2);
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> a_row = a;
  Eigen::VectorXd delta_free(n);
  delta_free << 1.2e-4, -3e-5, 9e-5, -1e-6;
  ContactSolver solver(law, n);
  std::vector<Eigen::VectorXd> solutions;
  for (double guess : {0.0, 1e-3, -1e-3, 5e-5}) {
    Eigen::VectorXd delta = Eigen::VectorXd::Constant(n, guess), force(n), residual(n);
    const ContactSolution s = solver.solve(a_row.data(), delta_free.data(), delta.data(), force.data());
    EXPECT_TRUE(s.converged) << "guess " << guess;
    EXPECT_LE(s.relative_residual, 1e-13) << "guess " << guess;
    // Independent check of F(delta) = delta - delta_free + A phi(delta).
    for (int i = 0; i < n; ++i) EXPECT_EQ(force[i], law.force(delta[i]));
    residual = delta - delta_free + a * force;
    EXPECT_LE(residual.lpNorm<Eigen::Infinity>(), 1e-13 * delta_free.lpNorm<Eigen::Infinity>());
    EXPECT_GT(force[0], 0.0);
    EXPECT_EQ(force[1], 0.0);  // lifted: exactly zero
    EXPECT_GT(force[2], 0.0);
    EXPECT_EQ(force[3], 0.0);
    solutions.push_back(delta);
  }
  for (const Eigen::VectorXd& d : solutions) {
    EXPECT_LE((d - solutions[0]).norm(), 1e-12 * solutions[0].norm());  // unique solution, to round-off
  }
}

TEST(ContactSolver, AllWheelsOffTheRailGiveZeroForces) {
  const model::ContactLaw law(model::ContactModel::Hertz, 8.6e10);
  const Eigen::MatrixXd a = random_compliance(2, 3);
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> a_row = a;
  const double delta_free[2] = {-1e-4, -2e-6};
  double delta[2] = {1e-4, 1e-4}, force[2];
  ContactSolver solver(law, 2);
  const ContactSolution s = solver.solve(a_row.data(), delta_free, delta, force);
  EXPECT_TRUE(s.converged);
  EXPECT_EQ(force[0], 0.0);
  EXPECT_EQ(force[1], 0.0);
  EXPECT_NEAR(delta[0], delta_free[0], 1e-19);  // delta = delta_free when no force acts
  EXPECT_NEAR(delta[1], delta_free[1], 1e-19);
}

TEST(ContactSolver, NonPositiveDefiniteComplianceThrows) {
  const model::ContactLaw law(model::ContactModel::Hertz, 8.6e10);
  const double a[4] = {1e-10, 2e-10, 2e-10, 1e-10};
  const double delta_free[2] = {1e-4, 1e-4};
  double delta[2] = {0, 0}, force[2];
  ContactSolver solver(law, 2);
  EXPECT_THROW(solver.solve(a, delta_free, delta, force), std::runtime_error);
}

// ---------------------------------------------------------------------------------------------
// Brute force: the whole coupled step as ONE dense non-linear system on (u, q, f) -- track DOFs,
// vehicle DOFs and contact forces -- solved by plain Newton with a dense LU each iteration, in the
// formulation of docs/dynamics.md: each wheel's load spread over its contact patch (weights B_j,
// mean interior compliance c_j), and each wheel's rail kink f_j Phi_j(x) carried without inertia
// (only u - sum_j Phi_j f_j enters the Newmark predictors and update):
//   K^ u - r(massive state) - sum_j [B_j + a0 M Phi_j + C ((a1 - 1/dt) Phi_j - v Phi_j')] f_j
//        - sum_j C Phi_j f_j,n / dt = 0
//   (K_v + a0 M_v + a1 C_v) q - r_q + sum_j e_j f_j = 0
//   f_j - phi(q_wj - B_j u - c_j f_j - r(x_j)) = 0
// then Newmark's update of the massive part, with the constants written out here. The kink shape is
// formed here independently of the run: its patch mean by Simpson quadrature (exact, piecewise) of
// phi(d) = L (1 - |d|/L)^2 / (4 kappa G A), its slope from phi at the patch ends.
struct MonolithicHistory {
  std::vector<std::vector<double>> force, vehicle;
  std::vector<double> rail_support;
};

/// phi_h(d) and d phi_h / dd of docs/dynamics.md section 5, by quadrature.
struct ReferenceKink {
  double length, shear, half;
  double phi(double d) const {
    const double s = 1.0 - std::abs(d) / length;
    return s > 0.0 ? 0.25 * length * shear * s * s : 0.0;
  }
  double value(double d) const {
    if (half == 0.0) return phi(d);
    // Simpson's rule on each piece between phi's breakpoints (-L, 0, L): exact, phi is quadratic there.
    std::vector<double> cuts = {d - half};
    for (double breakpoint : {-length, 0.0, length}) {
      if (breakpoint > d - half && breakpoint < d + half) cuts.push_back(breakpoint);
    }
    cuts.push_back(d + half);
    double sum = 0.0;
    for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
      const double lo = cuts[i], hi = cuts[i + 1];
      sum += (hi - lo) / 6.0 * (phi(lo) + 4.0 * phi(0.5 * (lo + hi)) + phi(hi));
    }
    return sum / (2.0 * half);
  }
  double slope(double d) const {
    if (half == 0.0)
      return d == 0.0 ? 0.0 : (d > 0 ? -0.5 : 0.5) * shear * std::max(0.0, 1.0 - std::abs(d) / length);
    return (phi(d + half) - phi(d - half)) / (2.0 * half);
  }
};

MonolithicHistory monolithic_reference(const model::Config& config, std::int64_t steps) {
  const model::Track track(config);
  const Eigen::MatrixXd k = testing::dense_track_matrix(track, 1, 0, 0);
  const Eigen::MatrixXd c = testing::dense_track_matrix(track, 0, 1, 0);
  const Eigen::MatrixXd m = testing::dense_track_matrix(track, 0, 0, 1);
  const model::TrainModel train = model::make_train(config.vehicle);
  const model::TrainMotion motion = model::train_motion(config, train.wheels);
  const model::ContactLaw law = model::make_contact_law(config.contact);
  const model::IrregularityProfile profile = model::make_irregularity_profile(config.irregularities);
  const double half = model::contact_patch_half_length(config, track);
  const ReferenceKink kink{track.element_length(0),
                           track.rail_section().shear_flexibility / track.rail_section().bending_stiffness,
                           half};
  const double beta = config.time.newmark_beta, gamma = config.time.newmark_gamma, dt = config.time.step;
  const double a0 = 1 / (beta * dt * dt), a1 = gamma / (beta * dt), a2 = 1 / (beta * dt),
               a3 = 1 / (2 * beta) - 1, a4 = gamma / beta - 1, a5 = dt / 2 * (gamma / beta - 2),
               a6 = dt * (1 - gamma), a7 = gamma * dt;
  const int n = static_cast<int>(track.dofs().size()), nv = train.dofs(),
            nw = static_cast<int>(train.wheels.size());
  const Eigen::MatrixXd kv = model::train_stiffness(train), cv = model::train_damping(train),
                        mv = model::train_mass(train);
  const Eigen::VectorXd gravity = model::train_gravity_load(train);
  const Eigen::MatrixXd k_eff = k + a0 * m + a1 * c, kv_eff = kv + a0 * mv + a1 * cv;
  const double speed = motion.speed;
  const auto wheel_x = [&](int j, double t) {
    return motion.leading_start - train.wheels[static_cast<std::size_t>(j)].offset + motion.speed * t;
  };
  const auto b_vector = [&](const model::RailPatch& p) {
    Eigen::VectorXd v = Eigen::VectorXd::Zero(n);
    for (int i = 0; i < p.terms; ++i)
      v[p.dofs[static_cast<std::size_t>(i)]] += p.weights[static_cast<std::size_t>(i)];
    return v;
  };
  // Phi_j (m/N) and d Phi_j / dx on every rail node's deflection.
  const auto kink_vectors = [&](double x, Eigen::VectorXd& value, Eigen::VectorXd& slope) {
    value = Eigen::VectorXd::Zero(n);
    slope = Eigen::VectorXd::Zero(n);
    for (std::int64_t node = 0; node < track.dofs().rail_nodes(); ++node) {
      const double d = x - track.rail_node_x(node);
      value[track.dofs().rail_deflection(node)] = kink.value(d);
      slope[track.dofs().rail_deflection(node)] = kink.slope(d);
    }
  };

  // Static start: K u = sum B_j P_j; wheels at the patch's mean rail deflection + r + (P/C_H)^(2/3);
  // car bodies in equilibrium.
  Eigen::VectorXd load = Eigen::VectorXd::Zero(n);
  for (int j = 0; j < nw; ++j)
    load += b_vector(track.rail_patch(wheel_x(j, 0), half)) *
            train.wheels[static_cast<std::size_t>(j)].static_load;
  Eigen::VectorXd u = k.ldlt().solve(load), v = Eigen::VectorXd::Zero(n), a = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(nv), qv = q, qa = q, f(nw);
  std::vector<int> body, wheel_dofs;
  for (int d = 0; d < nv; ++d) {
    if (d % model::kHalfCarDofs < model::half_car::kFirstWheelset) body.push_back(d);
  }
  for (int j = 0; j < nw; ++j) {
    const double p = train.wheels[static_cast<std::size_t>(j)].static_load;
    const model::RailPatch rp = track.rail_patch(wheel_x(j, 0), half);
    q[train.wheel_dof(j)] = b_vector(rp).dot(u) + rp.interior_compliance * p +
                            profile.elevation(wheel_x(j, 0)) +
                            std::cbrt(p * p / (law.coefficient() * law.coefficient()));
    f[j] = p;
    wheel_dofs.push_back(train.wheel_dof(j));
  }
  {
    const int nb = static_cast<int>(body.size());
    Eigen::MatrixXd kff(nb, nb);
    Eigen::VectorXd rhs(nb);
    for (int i = 0; i < nb; ++i) {
      rhs[i] = gravity[body[static_cast<std::size_t>(i)]];
      for (int w : wheel_dofs) rhs[i] -= kv(body[static_cast<std::size_t>(i)], w) * q[w];
      for (int jj = 0; jj < nb; ++jj)
        kff(i, jj) = kv(body[static_cast<std::size_t>(i)], body[static_cast<std::size_t>(jj)]);
    }
    const Eigen::VectorXd qb = kff.ldlt().solve(rhs);
    for (int i = 0; i < nb; ++i) q[body[static_cast<std::size_t>(i)]] = qb[i];
  }
  // The kink at t_n: displacement and velocity (total state minus massive state).
  Eigen::VectorXd kink_u = Eigen::VectorXd::Zero(n), kink_v = Eigen::VectorXd::Zero(n);
  for (int j = 0; j < nw; ++j) {
    Eigen::VectorXd value, slope;
    kink_vectors(wheel_x(j, 0), value, slope);
    kink_u += value * f[j];
    kink_v += speed * slope * f[j];
  }

  MonolithicHistory history;
  const auto record = [&]() {
    history.force.emplace_back(f.data(), f.data() + nw);
    history.vehicle.emplace_back(q.data(), q.data() + nv);
    history.rail_support.push_back(
        u[track.dofs().rail_deflection(track.dofs().rail_node_of_sleeper(track.middle_sleeper()))]);
  };
  record();
  const int size = n + nv + nw;
  for (std::int64_t s = 1; s <= steps; ++s) {
    const double t = static_cast<double>(s) * dt;
    std::vector<model::RailPatch> patches;
    std::vector<Eigen::VectorXd> bj, load_j, phi_j, slope_j;
    Eigen::VectorXd known = Eigen::VectorXd::Zero(n);
    for (int j = 0; j < nw; ++j) {
      patches.push_back(track.rail_patch(wheel_x(j, t), half));
      bj.push_back(b_vector(patches.back()));
      Eigen::VectorXd value, slope;
      kink_vectors(wheel_x(j, t), value, slope);
      phi_j.push_back(value);
      slope_j.push_back(slope);
      load_j.push_back(bj.back() + a0 * (m * value) + c * ((a1 - 1.0 / dt) * value - speed * slope));
      known += c * value * f[j] / dt;
    }
    const Eigen::VectorXd um = u - kink_u, vm = v - kink_v;  // the massive state at t_n
    const Eigen::VectorXd r_u = m * (a0 * um + a2 * vm + a3 * a) + c * (a1 * um + a4 * vm + a5 * a) + known;
    const Eigen::VectorXd r_q =
        gravity + mv * (a0 * q + a2 * qv + a3 * qa) + cv * (a1 * q + a4 * qv + a5 * qa);
    Eigen::VectorXd y(size);
    y << u, q, f;
    for (int iteration = 0; iteration < 50; ++iteration) {
      const Eigen::VectorXd un = y.head(n), qn = y.segment(n, nv), fn = y.tail(nw);
      Eigen::VectorXd residual(size);
      Eigen::MatrixXd jacobian = Eigen::MatrixXd::Zero(size, size);
      residual.head(n) = k_eff * un - r_u;
      residual.segment(n, nv) = kv_eff * qn - r_q;
      jacobian.topLeftCorner(n, n) = k_eff;
      jacobian.block(n, n, nv, nv) = kv_eff;
      for (int j = 0; j < nw; ++j) {
        const auto jj = static_cast<std::size_t>(j);
        const int wd = train.wheel_dof(j);
        residual.head(n) -= load_j[jj] * fn[j];
        residual[n + wd] += fn[j];
        jacobian.block(0, n + nv + j, n, 1) = -load_j[jj];
        jacobian(n + wd, n + nv + j) = 1.0;
        const double c_j = patches[jj].interior_compliance;
        const double delta = qn[wd] - bj[jj].dot(un) - c_j * fn[j] - profile.elevation(wheel_x(j, t));
        const double kh = law.stiffness(delta);
        residual[n + nv + j] = fn[j] - law.force(delta);
        jacobian.block(n + nv + j, 0, 1, n) = kh * bj[jj].transpose();
        jacobian(n + nv + j, n + wd) = -kh;
        jacobian(n + nv + j, n + nv + j) = 1.0 + kh * c_j;
      }
      const Eigen::VectorXd step = jacobian.partialPivLu().solve(-residual);
      y += step;
      if (step.tail(nw).lpNorm<Eigen::Infinity>() <= 1e-13 * 1e5 &&
          step.head(n + nv).lpNorm<Eigen::Infinity>() <= 1e-18) {
        break;
      }
    }
    const Eigen::VectorXd un = y.head(n), qn = y.segment(n, nv), fn = y.tail(nw);
    Eigen::VectorXd kink_u_new = Eigen::VectorXd::Zero(n), kink_v_new = Eigen::VectorXd::Zero(n);
    for (int j = 0; j < nw; ++j) {
      const auto jj = static_cast<std::size_t>(j);
      kink_u_new += phi_j[jj] * fn[j];
      kink_v_new += speed * slope_j[jj] * fn[j] + phi_j[jj] * (fn[j] - f[j]) / dt;
    }
    const Eigen::VectorXd um_new = un - kink_u_new;
    const Eigen::VectorXd an = a0 * (um_new - um) - a2 * vm - a3 * a, qan = a0 * (qn - q) - a2 * qv - a3 * qa;
    const Eigen::VectorXd vm_new = vm + a6 * a + a7 * an;
    qv += a6 * qa + a7 * qan;
    a = an;
    qa = qan;
    u = un;
    v = vm_new + kink_v_new;
    q = qn;
    f = fn;
    kink_u = kink_u_new;
    kink_v = kink_v_new;
    record();
  }
  return history;
}

// The per-step decomposition (the free solve with the windowed unit responses, vehicle inverse,
// Newton on the contact forces, superposition, the kink's massless bookkeeping) must reproduce the
// monolithic step: both solve the same equations, so they differ by round-off, the Newton
// tolerances and the responses' 1e-12 windows only. The tiny model: a compact half car on 14
// sleepers (122 unknowns in the monolithic system), 3 rail elements per bay, Rayleigh rail damping,
// 120 steps over a 1 mm cosine dip deep enough to lift the leading wheel. Tolerance 1e-9 relative
// (forces to the static load, displacements to their maxima). Found: 2e-11 (force), 1e-11 (rail),
// 4e-12 (vehicle): round-off of two different factorizations, magnified a0 = 4e8 times in the
// accelerations and carried forward by the (neutrally stable) scheme.
TEST(DynamicContact, PerStepSolveEqualsMonolithicNewton) {
  model::Config config = testing::compact_config(14);
  config.track.elements_per_bay = 3;
  config.rail.damping_ratio_1 = 0.02;
  config.rail.damping_ratio_2 = 0.02;
  config.time.duration = 0.012;
  const std::vector<model::Wheel> wheels = model::train_wheels(config.vehicle);
  const double x0 = model::train_motion(config, wheels).leading_start;
  model::IrregularityParams dip;
  dip.name = "irregularity.1";
  dip.type = "cosine-dip";
  dip.start = x0 + 0.1;
  dip.length = 0.3;
  dip.depth = 1e-3;
  config.irregularities.push_back(dip);

  const model::Track track(config);
  BandSolver band;
  RecordingSink sink;
  DynamicTimings timings;
  const RunSummary summary = run_dynamic_analysis(config, track, band, sink, {}, timings);
  const std::int64_t steps = summary.steps;
  ASSERT_EQ(steps, 120);
  const MonolithicHistory reference = monolithic_reference(config, steps);
  ASSERT_EQ(reference.force.size(), sink.steps.size());

  const double p = wheels[0].static_load;
  double max_q = 0.0, max_u = 0.0;
  for (std::size_t s = 0; s < sink.steps.size(); ++s) {
    for (double value : reference.vehicle[s]) max_q = std::max(max_q, std::abs(value));
    max_u = std::max(max_u, std::abs(reference.rail_support[s]));
  }
  double force_error = 0.0, vehicle_error = 0.0, rail_error = 0.0;
  bool lost_contact = false;
  for (std::size_t s = 0; s < sink.steps.size(); ++s) {
    force_error =
        std::max(force_error, testing::max_difference(sink.steps[s].contact_force, reference.force[s]));

    vehicle_error = std::max(
        vehicle_error, testing::max_difference(sink.steps[s].vehicle_displacement, reference.vehicle[s]));
    rail_error =
        std::max(rail_error, std::abs(sink.steps[s].probe[static_cast<int>(Probe::RailSupport)].displacement -
                                      reference.rail_support[s]));
    lost_contact = lost_contact || sink.steps[s].contact_force[0] == 0.0;
  }
  EXPECT_TRUE(lost_contact)
      << "the dip should lift the leading wheel, so that loss of contact is compared too";
  EXPECT_LE(force_error, 1e-9 * p);
  EXPECT_LE(vehicle_error, 1e-9 * max_q);
  EXPECT_LE(rail_error, 1e-9 * max_u);
  EXPECT_LE(timings.max_contact_residual, 1e-8);
  std::cout << "monolithic vs per-step: force " << force_error / p << ", vehicle " << vehicle_error / max_q
            << ", rail " << rail_error / max_u << " (relative)\n";
}

// A deep dip (cosine, 3 mm over 0.4 m) at 160 km/h: the wheels cannot follow it, the contact force
// is exactly zero for some steps, then the wheel lands again with an impact above the static load
// and the contact is recovered. The contact equations meet 1e-8 at every step.
TEST(DynamicContact, LossAndRecoveryOverADeepDip) {
  model::Config config = testing::compact_config(40);
  const std::vector<model::Wheel> wheels = model::train_wheels(config.vehicle);
  const double x0 = model::train_motion(config, wheels).leading_start;
  model::IrregularityParams dip;
  dip.name = "irregularity.1";
  dip.type = "cosine-dip";
  dip.start = x0 + 1.0;
  dip.length = 0.4;
  dip.depth = 3e-3;
  config.irregularities.push_back(dip);
  config.time.duration = 2.5 / config.vehicle.speed;  // the leading wheel runs 2.5 m: 1 m beyond the dip
  const model::Track track(config);
  BandSolver band;
  RecordingSink sink;
  DynamicTimings timings;
  run_dynamic_analysis(config, track, band, sink, {}, timings);

  const double p = wheels[0].static_load;
  std::int64_t first_zero = -1, last_zero = -1, zero_steps = 0;
  double max_force = 0.0;
  for (const auto& s : sink.steps) {
    const double f = s.contact_force[0];
    EXPECT_GE(f, 0.0);
    if (f == 0.0) {
      if (first_zero < 0) first_zero = s.step;
      last_zero = s.step;
      ++zero_steps;
    }
    max_force = std::max(max_force, f);
  }
  ASSERT_GE(zero_steps, 5) << "the leading wheel should leave the rail for several steps";
  // Contact lost while the wheel is over the dip: x in [start, start + length].
  const double x_first = sink.steps[static_cast<std::size_t>(first_zero)].wheel_position[0];
  EXPECT_GE(x_first, dip.start);
  EXPECT_LE(x_first, dip.start + dip.length);
  // Recovered: the wheel is back on the rail well before it leaves the dip region + 0.5 m, and stays
  // there to the end of the run (so every step after last_zero has contact by construction; what
  // matters is that last_zero is early). At the end the force is back within 25 % of the static
  // load (the wheelset's bounce after the impact decays within ~10 ms at these dampings).
  const double x_last = sink.steps[static_cast<std::size_t>(last_zero)].wheel_position[0];
  EXPECT_LE(x_last, dip.start + dip.length + 0.5);
  EXPECT_NEAR(sink.steps.back().contact_force[0], p, 0.25 * p);
  EXPECT_GT(max_force, 1.5 * p);  // the landing is an impact
  EXPECT_LE(timings.max_contact_residual, 1e-8);
  // The run's own count of (wheel, step) pairs without contact agrees with the records (steps >= 1).
  std::int64_t pairs_without_contact = 0;
  for (const auto& s : sink.steps) {
    for (double f : s.contact_force) pairs_without_contact += s.step > 0 && f == 0.0 ? 1 : 0;
  }
  EXPECT_EQ(timings.wheel_steps_without_contact, pairs_without_contact);
  std::cout << "leading wheel off the rail for " << zero_steps << " steps ("
            << zero_steps * config.time.step * 1e3 << " ms), peak force " << max_force / p << " x static\n";
}

// The recorded state satisfies the contact law at every step: for each wheel the compression
// delta = z_wheel - z_rail(x) - r(x), formed from the recorded wheelset displacement, rail deflection
// at the contact point and the profile, is the law's compression for the recorded force when in
// contact, and <= 0 when the force is zero. Tolerance: the Newton target (1e-13 of the compressions
// ~1e-4 m) plus the round-off of forming delta from displacements of ~1e-3 m: 1e-15 m; bound
// 1e-12 m, far below the 1e-5 m scale of compression changes.
TEST(DynamicContact, RecordedStateSatisfiesTheContactLaw) {
  model::Config config = testing::compact_config(40);
  const model::TrainModel train = model::make_train(config.vehicle);
  model::IrregularityParams dip;
  dip.name = "irregularity.1";
  dip.type = "cosine-dip";
  dip.start = model::train_motion(config, train.wheels).leading_start + 0.5;
  dip.length = 0.4;
  dip.depth = 3e-3;
  config.irregularities.push_back(dip);
  config.time.duration = 0.04;
  const model::Track track(config);
  const model::ContactLaw law = model::make_contact_law(config.contact);
  const model::IrregularityProfile profile = model::make_irregularity_profile(config.irregularities);
  BandSolver band;
  RecordingSink sink;
  run_dynamic_analysis(config, track, band, sink);
  int in_contact = 0, lifted = 0;
  for (const auto& s : sink.steps) {
    ASSERT_EQ(s.rail_deflection_at_wheel.size(), 4u);
    for (std::size_t j = 0; j < 4; ++j) {
      const double delta =
          s.vehicle_displacement[static_cast<std::size_t>(train.wheel_dof(static_cast<int>(j)))] -
          s.rail_deflection_at_wheel[j] - profile.elevation(s.wheel_position[j]);
      if (s.contact_force[j] > 0.0) {
        EXPECT_NEAR(delta, law.compression(s.contact_force[j]), 1e-12) << "step " << s.step << " wheel " << j;
        ++in_contact;
      } else {
        EXPECT_LE(delta, 1e-12) << "step " << s.step << " wheel " << j;
        ++lifted;
      }
    }
  }
  EXPECT_GT(lifted, 0);
  EXPECT_GT(in_contact, 0);
}

// A wheel flat enters the contact compression: delta = z_wheel - z_rail - r(x) - r_wheel(x) for the
// flat wheel (model/wheel_defects.hpp), and the wheel unloads over the flat. Checked on the recorded
// state as RecordedStateSatisfiesTheContactLaw (same tolerance), with a 50 mm new flat on wheel 2
// (index 1) that reaches the rail 0.2 m after the start. At t = 0 the static start stands each wheel
// on its own surface; standing still with the flat under a wheel at t = 0 nothing moves.
TEST(DynamicContact, WheelFlatEntersTheCompression) {
  model::Config config = testing::compact_config(40);
  const model::TrainModel train = model::make_train(config.vehicle);
  const double x1 = model::train_motion(config, train.wheels).leading_start - train.wheels[1].offset;
  model::WheelDefectParams flat;
  flat.name = "wheel_defect.1";
  flat.type = "flat";
  flat.length = 0.05;
  flat.position = x1 + 0.2;
  flat.wheels = {2};
  config.wheel_defects.push_back(flat);
  config.time.duration = 0.4 / config.vehicle.speed;
  const model::Track track(config);
  const model::ContactLaw law = model::make_contact_law(config.contact);
  const model::IrregularityProfile profile = model::make_irregularity_profile(config.irregularities);
  const model::WheelDefectProfile defects =
      model::make_wheel_defect_profile(config.wheel_defects, 4, config.contact.wheel_radius);
  BandSolver band;
  RecordingSink sink;
  run_dynamic_analysis(config, track, band, sink);
  double min_flat = INFINITY, min_other = INFINITY;
  for (const auto& s : sink.steps) {
    for (std::size_t j = 0; j < 4; ++j) {
      const double delta =
          s.vehicle_displacement[static_cast<std::size_t>(train.wheel_dof(static_cast<int>(j)))] -
          s.rail_deflection_at_wheel[j] - profile.elevation(s.wheel_position[j]) -
          defects.elevation(j, s.wheel_position[j]);
      if (s.contact_force[j] > 0.0) {
        EXPECT_NEAR(delta, law.compression(s.contact_force[j]), 1e-12) << "step " << s.step << " wheel " << j;
      } else {
        EXPECT_LE(delta, 1e-12) << "step " << s.step << " wheel " << j;
      }
    }
    min_flat = std::min(min_flat, s.contact_force[1]);
    min_other = std::min(min_other, s.contact_force[0]);
  }
  const double p = train.wheels[1].static_load;
  EXPECT_LT(min_flat, 0.5 * p);   // the flat wheel unloads (a 0.68 mm deep flat at 160 km/h)
  EXPECT_GT(min_other, 0.8 * p);  // the others hardly notice
  std::cout << "flat wheel's least force " << min_flat / p << " x static, leading wheel's " << min_other / p
            << "\n";

  // Standing still with the flat's deepest point under wheel 2: static start, no transient.
  config.vehicle.speed = 0.0;
  config.time.duration = 0.01;
  config.wheel_defects[0].position = x1 - 0.025;  // the flat's middle (its chord's centre) under the wheel
  BandSolver band2;
  RecordingSink still;
  run_dynamic_analysis(config, track, band2, still);
  double max_acceleration = 0.0, max_change = 0.0;
  for (const auto& s : still.steps) {
    for (double a : s.vehicle_acceleration) max_acceleration = std::max(max_acceleration, std::abs(a));
    for (std::size_t j = 0; j < 4; ++j)
      max_change = std::max(max_change, std::abs(s.contact_force[j] - still.steps[0].contact_force[j]));
  }
  EXPECT_LE(max_acceleration, 1e-6);  // m/s^2: round-off, as the smooth standing-still test
  EXPECT_LE(max_change, 1e-9 * p);    // N
  EXPECT_NEAR(still.steps[0].contact_force[1], p, 1e-9 * p);
}

}  // namespace
}  // namespace dati::solver
