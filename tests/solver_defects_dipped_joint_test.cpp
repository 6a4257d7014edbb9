// A dipped rail joint on the full track: the ICE2 half car of the paper runs over a
// V-shaped joint of total angle 2 alpha; the peak contact force after the joint against the P2 trend of
// Jenkins et al. (1974; docs/validation.md):
//   P2 - P0 = 2 alpha v sqrt(m_u/(m_u+m_t)) [1 - C_t pi / (4 sqrt(k_t (m_u+m_t)))] sqrt(k_t m_u),
// linear in 2 alpha v. m_u is the unsprung mass per wheel (half the wheelset, 1100 kg); the track's
// k_t, m_t, C_t per wheel are fitted to this track's own point dynamic stiffness at the joint below
// 24 Hz (D(f) = k_t - m_t w^2 + i w C_t), and Jenkins' published British values (245 kg, 150 MN/m,
// 55.4 kN s/m) are shown beside them. The ratio is REPORTED (test output, docs/validation.md); the
// test asserts the trend (linear in 2 alpha v, growing with speed and with depth) and the order of
// magnitude.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <numbers>
#include <vector>

#include <Eigen/Dense>

#include "model/train.hpp"
#include "solver_dynamic_testing.hpp"

namespace dati::solver {
namespace {

using testing::RecordingSink;
constexpr double kPi = std::numbers::pi;
constexpr double kUnsprungMass = 1100.0;  // kg, half the ICE2 wheelset (parameters.hpp default 2200 kg)

/// Jenkins' single-wheel track: mass (kg), stiffness (N/m), damping (N s/m).
struct LumpedTrack {
  double mass, stiffness, damping;
};

double jenkins_p2_increase(const LumpedTrack& t, double total_angle, double speed) {
  const double m = kUnsprungMass + t.mass;
  return total_angle * speed * std::sqrt(kUnsprungMass / m) *
         (1.0 - t.damping * kPi / (4.0 * std::sqrt(t.stiffness * m))) *
         std::sqrt(t.stiffness * kUnsprungMass);
}

/// The track's point dynamic stiffness at the rail point x, D(f) = 1 / H(f) with
/// H = N^T (K - w^2 M + i w C)^-1 N + interior compliance (dense complex solve: a reference, not the
/// solver under test), fitted by least squares to k_t - m_t w^2 (real part) and w C_t (imaginary part)
/// at 11 frequencies from 0 to f_max. Prints D(f) beside the fit.
LumpedTrack equivalent_track(const model::Track& track, double x, double f_max) {
  using Complex = std::complex<double>;
  const Eigen::MatrixXcd K = testing::dense_track_matrix(track, 1, 0, 0).cast<Complex>();
  const Eigen::MatrixXcd C = testing::dense_track_matrix(track, 0, 1, 0).cast<Complex>();
  const Eigen::MatrixXcd M = testing::dense_track_matrix(track, 0, 0, 1).cast<Complex>();
  const model::RailPoint p = track.rail_point(x);
  Eigen::VectorXcd load = Eigen::VectorXcd::Zero(K.rows());
  for (std::size_t k = 0; k < 4; ++k) load(p.dofs[k]) += p.weights[k];
  constexpr int kPoints = 11;
  Eigen::MatrixXd real_design(kPoints, 2);
  Eigen::VectorXd real_part(kPoints);
  std::vector<Complex> stiffness(kPoints);
  double imag_dot = 0.0, omega_dot = 0.0;
  for (int i = 0; i < kPoints; ++i) {
    const double omega = 2.0 * kPi * f_max * i / (kPoints - 1);
    const Eigen::MatrixXcd a = K - omega * omega * M + Complex(0.0, omega) * C;
    const Eigen::VectorXcd u = a.partialPivLu().solve(load);
    Complex receptance = p.interior_compliance;
    for (std::size_t k = 0; k < 4; ++k) receptance += p.weights[k] * u(p.dofs[k]);
    stiffness[static_cast<std::size_t>(i)] = 1.0 / receptance;
    real_design(i, 0) = 1.0;
    real_design(i, 1) = -omega * omega;
    real_part(i) = stiffness[static_cast<std::size_t>(i)].real();
    imag_dot += stiffness[static_cast<std::size_t>(i)].imag() * omega;
    omega_dot += omega * omega;
  }
  const Eigen::Vector2d km = real_design.colPivHouseholderQr().solve(real_part);
  const LumpedTrack fit{km(1), km(0), imag_dot / omega_dot};
  for (int i = 0; i < kPoints; i += 2) {
    const double omega = 2.0 * kPi * f_max * i / (kPoints - 1);
    const Complex d = stiffness[static_cast<std::size_t>(i)];
    std::printf("[ info ] D(%4.1f Hz) = %.4g %+.4g i N/m; fit %.4g %+.4g i\n", f_max * i / (kPoints - 1),
                d.real(), d.imag(), fit.stiffness - fit.mass * omega * omega, fit.damping * omega);
  }
  return fit;
}

struct JointRun {
  double static_load = 0.0;  ///< P0, N
  /// max over the time after the joint of the 1 ms running mean of (F - F_smooth), the leading wheel's
  /// force minus its force at the same step on the smooth rail, N: the joint's own increase, without
  /// the sleeper-passing variation that both runs share (+-1.4 % of P0 at 40 m/s, measured).
  double increase = 0.0;
  double raw_peak = 0.0;           ///< max of the force itself after the joint, N
  double residual_at_joint = 0.0;  ///< max |F - F_smooth| over the 0.1 m before the joint, N
};

// The paper's track and ICE2 car (docs/input.md defaults), 60 sleepers; the V (dipped-joint, linear arms) is
// 2 m long, its bottom (the joint) at mid-bay 6.5 bays ahead of the leading wheel's start. The run ends
// when the leading wheel is 1 m past the joint, before the second wheel (2.5 m behind) reaches the V.
// Time step 2e-5 s: halving it changes no increase by more than 0.1 kN (measured).
model::Config joint_config(double total_angle, double speed) {
  model::Config config;
  config.track.sleepers = 60;
  config.vehicle.speed = speed;
  config.time.step = 2e-5;
  config.time.duration = 0.01;  // placeholder for train_motion (the start does not depend on it)
  const std::vector<model::Wheel> wheels = model::train_wheels(config.vehicle);
  const double lead = model::train_motion(config, wheels).leading_start;
  const double spacing = config.track.sleeper_spacing;
  const double joint = (std::ceil((lead + 1.2) / spacing) + 0.5) * spacing;  // mid-bay
  model::IrregularityParams dip;
  dip.name = "irregularity.1";
  dip.type = "dipped-joint";
  dip.shape = "linear";
  dip.start = joint - 1.0;
  dip.length = 2.0;
  dip.angle = total_angle;
  config.irregularities.push_back(dip);
  config.time.duration = (joint + 1.0 - lead) / speed;
  return config;
}

/// The leading wheel's contact force at every step.
std::vector<double> leading_wheel_force(const model::Config& config, std::vector<double>* position = nullptr,
                                        double* static_load = nullptr) {
  const RecordingSink sink = testing::record_run(config);
  std::vector<double> force;
  for (const auto& step : sink.steps) {
    force.push_back(step.contact_force[0]);
    if (position != nullptr) position->push_back(step.wheel_position[0]);
  }
  if (static_load != nullptr) *static_load = sink.layout_.static_wheel_load;
  return force;
}

JointRun run_joint(double total_angle, double speed, const std::vector<double>& smooth_force) {
  const model::Config config = joint_config(total_angle, speed);
  const double joint = config.irregularities[0].start + 1.0;
  JointRun result;
  std::vector<double> position;
  const std::vector<double> force = leading_wheel_force(config, &position, &result.static_load);
  EXPECT_EQ(force.size(), smooth_force.size());
  const auto window = static_cast<std::size_t>(std::lround(1e-3 / config.time.step));
  double sum = 0.0;
  double before_joint = 0.0;  // the largest |F - F_smooth| in the last 0.1 m before the joint
  for (std::size_t i = 0; i < force.size() && i < smooth_force.size(); ++i) {
    const double difference = force[i] - smooth_force[i];
    sum += difference;
    if (i >= window) sum -= force[i - window] - smooth_force[i - window];
    if (position[i] < joint) {
      if (position[i] > joint - 0.1) before_joint = std::max(before_joint, std::abs(difference));
      continue;
    }
    result.raw_peak = std::max(result.raw_peak, force[i]);
    if (i + 1 >= window) result.increase = std::max(result.increase, sum / static_cast<double>(window));
  }
  // What is left at the joint of the response to the V's first kink, 1 m before it (mostly the bogie
  // following the wheel down the arm through the primary suspension: slow), adds to the increase. It
  // must stay a small share: below 10 % of the increase (measured up to 6.6 %, at 20 m/s).
  result.residual_at_joint = before_joint;
  EXPECT_LT(before_joint, 0.1 * result.increase) << "2 alpha " << total_angle << ", v " << speed;
  return result;
}

TEST(DippedJointOnTheTrack, PeakForceFollowsJenkinsTrendInTwoAlphaV) {
  const double angles[] = {2.5e-3, 5e-3};  // rad: V depth (length/2) tan alpha = 1.25 and 2.5 mm
  const double speeds[] = {10.0, 20.0, 40.0};
  const model::Config config = joint_config(angles[0], speeds[0]);
  const model::Track track(config);
  const double joint = config.irregularities[0].start + 1.0;
  const LumpedTrack fitted = equivalent_track(track, joint, 24.0);
  const LumpedTrack british{245.0, 150e6, 55.4e3};  // Jenkins et al. 1974, per wheel
  std::printf(
      "[ info ] equivalent track at the joint (0-24 Hz fit): m_t = %.0f kg, k_t = %.4g N/m, C_t = %.4g N "
      "s/m\n",
      fitted.mass, fitted.stiffness, fitted.damping);

  std::vector<std::vector<double>> smooth;  // the smooth rail's force history at each speed
  for (const double speed : speeds) {
    model::Config smooth_config = joint_config(angles[0], speed);
    smooth_config.irregularities.clear();
    smooth.push_back(leading_wheel_force(smooth_config));
  }
  std::vector<double> slopes;  // (P - P0) / (2 alpha v), N per (rad m/s)
  double increases[2][3] = {};
  for (std::size_t a = 0; a < 2; ++a) {
    const double angle = angles[a];
    double previous = 0.0;
    for (std::size_t v = 0; v < 3; ++v) {
      const double speed = speeds[v];
      const JointRun r = run_joint(angle, speed, smooth[v]);
      const double increase = r.increase;
      increases[a][v] = increase;
      const double ratio_fitted = increase / jenkins_p2_increase(fitted, angle, speed);
      const double ratio_british = increase / jenkins_p2_increase(british, angle, speed);
      std::printf(
          "[ info ] 2 alpha = %.4f rad (depth %.2f mm), v = %4.1f m/s: P0 %.1f kN, raw peak %.1f kN, "
          "P - P0 = %.1f kN; Jenkins P2 - P0 %.1f kN (this track's equivalent, ratio %.2f), %.1f kN "
          "(British constants, ratio %.2f); first kink's residual at the joint %.1f kN\n",
          angle, 1e3 * std::tan(0.5 * angle), speed, r.static_load / 1e3, r.raw_peak / 1e3, increase / 1e3,
          jenkins_p2_increase(fitted, angle, speed) / 1e3, ratio_fitted,
          jenkins_p2_increase(british, angle, speed) / 1e3, ratio_british, r.residual_at_joint / 1e3);
      EXPECT_GT(increase, previous) << "the peak grows with speed";
      previous = increase;
      slopes.push_back(increase / (angle * speed));
      // Order of magnitude only: Jenkins' form is a two-mass idealisation of a track whose dynamic
      // stiffness leaves the k - m w^2 + i w c shape above ~25 Hz (the ballast resonance near 45 Hz;
      // D(f) printed above), and its peak is not the same event as the full track's first peak.
      EXPECT_GT(ratio_fitted, 0.8);
      EXPECT_LT(ratio_fitted, 2.5);
    }
  }
  // The trend: linear in 2 alpha v. Over a 8x range of 2 alpha v, each (P - P0) / (2 alpha v) within 5 %
  // of their mean: the Hertz contact stiffens with the load (in Jenkins' lumped model the same contact
  // moves the ratio by +-2.3 % over a 4x range, tests/model_rail_irregularities_test.cpp).
  double mean = 0.0;
  for (const double s : slopes) mean += s / static_cast<double>(slopes.size());
  for (const double s : slopes) EXPECT_NEAR(s / mean, 1.0, 0.05);
  const auto [lo, hi] = std::minmax_element(slopes.begin(), slopes.end());
  std::printf("[ info ] (P - P0) / (2 alpha v): mean %.1f kN per (rad m/s), spread %+.1f %% .. %+.1f %%\n",
              mean / 1e3, 100.0 * (*lo / mean - 1.0), 100.0 * (*hi / mean - 1.0));
  // The deeper joint gives the larger increase at every speed.
  for (std::size_t v = 0; v < 3; ++v) EXPECT_GT(increases[1][v], increases[0][v]) << speeds[v];
}

}  // namespace
}  // namespace dati::solver
