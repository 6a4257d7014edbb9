#pragma once
// The paper's vehicle (Appendix 2): a 10-DOF half car on one rail, and trains of identical half
// cars. The moving-force "train" (constant wheel loads) has no vehicle DOFs.
//
// Geometry (train running towards +x, s = distance AHEAD of the carbody centre):
//   bogie 1 (front) at s = +l_c, bogie 2 (rear) at s = -l_c, l_c = bogie_spacing / 2;
//   wheelset 1 at bogie 1 + l_t, wheelset 2 at bogie 1 - l_t, wheelset 3 at bogie 2 + l_t,
//   wheelset 4 at bogie 2 - l_t, l_t = wheelbase / 2 (wheelset k is axle k-1 of model/train.hpp).
// Signs (model/conventions.hpp): bounce z positive DOWN, pitch psi positive nose-down, so a point at
// s on a body moves down by z + s psi.
// Matrices are derived from the spring energies (not copied from the paper's printed matrix, whose
// pitch rows carry sign typos):
//   V = 1/2 k_t [(z_c + l_c psi_c - z_t1)^2 + (z_c - l_c psi_c - z_t2)^2]
//     + 1/2 k_w sum over bogies b [(z_tb + l_t psi_tb - z_w,front)^2 + (z_tb - l_t psi_tb - z_w,rear)^2]
// with k_t = secondary_stiffness / 2 (per bogie, one rail) and k_w = primary_stiffness / 2 (per
// wheelset, one rail); damping alike with c_t, c_w. Masses and inertias are the whole vehicle's,
// halved.

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "model/parameters.hpp"
#include "model/train.hpp"

namespace dati::model {

/// DOFs of one half car, in the paper's order.
inline constexpr int kHalfCarDofs = 10;
namespace half_car {
inline constexpr int kCarbodyBounce = 0;        ///< z_c, m
inline constexpr int kCarbodyPitch = 1;         ///< psi_c, rad
inline constexpr int kBogieBounce[2] = {2, 4};  ///< z_t1, z_t2, m
inline constexpr int kBogiePitch[2] = {3, 5};   ///< psi_t1, psi_t2, rad
inline constexpr int kFirstWheelset = 6;        ///< z_w1 .. z_w4 at 6..9, m
inline constexpr int wheelset(int axle) {
  return kFirstWheelset + axle;
}  ///< axle 0..3, front to back
/// "carbody bounce", "bogie 2 pitch", "wheelset 3", ...
const char* dof_name(int dof);
}  // namespace half_car

using HalfCarMatrix = Eigen::Matrix<double, kHalfCarDofs, kHalfCarDofs>;
using HalfCarVector = Eigen::Matrix<double, kHalfCarDofs, 1>;

/// One half car: symmetric mass (kg, kg m^2), stiffness and damping matrices in the DOF order above,
/// and its gravity load (N, positive downward; zero on the pitch DOFs).
struct HalfCar {
  HalfCarMatrix mass = HalfCarMatrix::Zero();
  HalfCarMatrix stiffness = HalfCarMatrix::Zero();
  HalfCarMatrix damping = HalfCarMatrix::Zero();
  HalfCarVector gravity_load = HalfCarVector::Zero();
  double half_bogie_spacing = 0.0;  ///< l_c, m
  double half_wheelbase = 0.0;      ///< l_t, m
};

/// The half car of `vehicle` (whole-vehicle values halved). Throws std::invalid_argument naming the
/// key when a mass, inertia or spacing is not positive or a stiffness/damping is negative.
HalfCar make_half_car(const VehicleParams& vehicle);

/// Static equilibrium of a half car under gravity with its wheelsets held at wheel_z (m, down):
/// the carbody and bogie DOFs follow from K_ff q_f = F_f - K_fw z_w. The wheel loads on the rail
/// are statically determinate (they do not depend on wheel_z); see static_wheel_loads.
HalfCarVector static_state(const HalfCar& car, const std::array<double, 4>& wheel_z);
/// The unstrained car resting on wheelsets at wheel_z (gravity not applied): every spring at zero
/// force (the half car is statically determinate, so any wheel heights are compatible).
HalfCarVector unstrained_state(const HalfCar& car, const std::array<double, 4>& wheel_z);
/// Contact forces (N, on the rail, downward) that hold `state` in equilibrium under gravity with no
/// acceleration or velocity: F_w - (K q)_w for each wheelset.
std::array<double, 4> static_wheel_loads(const HalfCar& car, const HalfCarVector& state);

/// The train as the dynamic analysis sees it: wheels (model/train.hpp order: leading wheel first,
/// vehicle v owns wheels 4v .. 4v+3, axle order) and, for half cars, `vehicles` identical cars with
/// DOFs vehicle * 10 + local DOF (block-diagonal matrices). Moving forces: vehicles = 0.
struct TrainModel {
  VehicleModel model = VehicleModel::HalfCar;
  std::vector<Wheel> wheels;
  int vehicles = 0;
  HalfCar car;  ///< valid when vehicles > 0

  int dofs() const { return kHalfCarDofs * vehicles; }
  /// Global vehicle DOF of a wheel's wheelset (half cars only).
  int wheel_dof(int wheel) const;
  /// "vehicle 0 carbody bounce", ... for every vehicle DOF.
  std::vector<std::string> dof_names() const;
  std::string dof_name(int dof) const;
};

/// Builds the train of `vehicle` ([vehicle] count, length, model).
TrainModel make_train(const VehicleParams& vehicle);

/// Block-diagonal global matrices of the train's vehicles (dofs() x dofs()), for tests and
/// reference solutions; the analysis itself works per vehicle.
Eigen::MatrixXd train_mass(const TrainModel& train);
Eigen::MatrixXd train_stiffness(const TrainModel& train);
Eigen::MatrixXd train_damping(const TrainModel& train);
Eigen::VectorXd train_gravity_load(const TrainModel& train);

}  // namespace dati::model
