#include "model/vehicle.hpp"

#include <sstream>
#include <stdexcept>

#include <Eigen/Cholesky>

#include "model/conventions.hpp"
#include "model/input_rules.hpp"

namespace dati::model {

namespace half_car {
const char* dof_name(int dof) {
  static constexpr const char* kNames[kHalfCarDofs] = {
      "carbody bounce", "carbody pitch", "bogie 1 bounce", "bogie 1 pitch", "bogie 2 bounce",
      "bogie 2 pitch",  "wheelset 1",    "wheelset 2",     "wheelset 3",    "wheelset 4"};
  return dof >= 0 && dof < kHalfCarDofs ? kNames[dof] : "unknown vehicle DOF";
}
}  // namespace half_car

namespace {

void require_positive(const char* key, double value) {
  if (!(value > 0.0)) {
    throw InputError(std::string("vehicle.") + key, shown_default(value), "must be > 0");
  }
}

void require_non_negative(const char* key, double value) {
  if (!(value >= 0.0)) {
    throw InputError(std::string("vehicle.") + key, shown_default(value), "must be >= 0");
  }
}

/// Adds the matrix of one spring (or dashpot) of constant k whose compression is e = a . q.
void add_spring(HalfCarMatrix& matrix, double k, const HalfCarVector& a) {
  matrix += k * a * a.transpose();
}

/// The compression vectors of the six suspension elements: the secondary spring of each bogie, then
/// the primary spring of each wheelset. Compression = upper body point minus lower body point (z down).
std::array<HalfCarVector, 6> suspension_vectors(double l_c, double l_t) {
  using namespace half_car;
  std::array<HalfCarVector, 6> a;
  for (auto& v : a) v.setZero();
  const double bogie_arm[2] = {+l_c, -l_c};
  for (int b = 0; b < 2; ++b) {
    a[static_cast<std::size_t>(b)][kCarbodyBounce] = 1.0;
    a[static_cast<std::size_t>(b)][kCarbodyPitch] = bogie_arm[b];
    a[static_cast<std::size_t>(b)][kBogieBounce[b]] = -1.0;
  }
  const double wheel_arm[2] = {+l_t, -l_t};
  for (int axle = 0; axle < 4; ++axle) {
    const int bogie = axle / 2;
    HalfCarVector& v = a[static_cast<std::size_t>(2 + axle)];
    v[kBogieBounce[bogie]] = 1.0;
    v[kBogiePitch[bogie]] = wheel_arm[axle % 2];
    v[wheelset(axle)] = -1.0;
  }
  return a;
}

/// Splits the car's DOFs into the six body DOFs (f) and the four wheelsets (w).
Eigen::Matrix<double, 6, 1> body_rhs_from_wheels(const HalfCar& car, const std::array<double, 4>& wheel_z,
                                                 const HalfCarVector& load) {
  Eigen::Matrix<double, 6, 1> rhs = load.head<6>();
  for (int axle = 0; axle < 4; ++axle) {
    rhs -= car.stiffness.block<6, 1>(0, half_car::wheelset(axle)) * wheel_z[static_cast<std::size_t>(axle)];
  }
  return rhs;
}

HalfCarVector solve_bodies(const HalfCar& car, const std::array<double, 4>& wheel_z,
                           const HalfCarVector& load) {
  const Eigen::Matrix<double, 6, 6> k_ff = car.stiffness.topLeftCorner<6, 6>();
  const Eigen::LLT<Eigen::Matrix<double, 6, 6>> factor(k_ff);
  HalfCarVector state;
  state.head<6>() = factor.solve(body_rhs_from_wheels(car, wheel_z, load));
  for (int axle = 0; axle < 4; ++axle)
    state[half_car::wheelset(axle)] = wheel_z[static_cast<std::size_t>(axle)];
  return state;
}

}  // namespace

HalfCar make_half_car(const VehicleParams& vehicle) {
  require_positive("carbody_mass", vehicle.carbody_mass);
  require_positive("carbody_pitch_inertia", vehicle.carbody_pitch_inertia);
  require_positive("bogie_mass", vehicle.bogie_mass);
  require_positive("bogie_pitch_inertia", vehicle.bogie_pitch_inertia);
  require_positive("wheelset_mass", vehicle.wheelset_mass);
  require_positive("primary_stiffness", vehicle.primary_stiffness);
  require_positive("secondary_stiffness", vehicle.secondary_stiffness);
  require_non_negative("primary_damping", vehicle.primary_damping);
  require_non_negative("secondary_damping", vehicle.secondary_damping);
  require_positive("bogie_spacing", vehicle.bogie_spacing);
  require_positive("wheelbase", vehicle.wheelbase);

  using namespace half_car;
  HalfCar car;
  car.half_bogie_spacing = 0.5 * vehicle.bogie_spacing;
  car.half_wheelbase = 0.5 * vehicle.wheelbase;

  // One rail carries half of everything.
  const double carbody_mass = 0.5 * vehicle.carbody_mass;
  const double carbody_inertia = 0.5 * vehicle.carbody_pitch_inertia;
  const double bogie_mass = 0.5 * vehicle.bogie_mass;
  const double bogie_inertia = 0.5 * vehicle.bogie_pitch_inertia;
  const double wheelset_mass = 0.5 * vehicle.wheelset_mass;
  const double k_secondary = 0.5 * vehicle.secondary_stiffness;
  const double c_secondary = 0.5 * vehicle.secondary_damping;
  const double k_primary = 0.5 * vehicle.primary_stiffness;
  const double c_primary = 0.5 * vehicle.primary_damping;

  car.mass(kCarbodyBounce, kCarbodyBounce) = carbody_mass;
  car.mass(kCarbodyPitch, kCarbodyPitch) = carbody_inertia;
  for (int b = 0; b < 2; ++b) {
    car.mass(kBogieBounce[b], kBogieBounce[b]) = bogie_mass;
    car.mass(kBogiePitch[b], kBogiePitch[b]) = bogie_inertia;
  }
  for (int axle = 0; axle < 4; ++axle) car.mass(wheelset(axle), wheelset(axle)) = wheelset_mass;

  const auto a = suspension_vectors(car.half_bogie_spacing, car.half_wheelbase);
  for (std::size_t s = 0; s < a.size(); ++s) {
    const bool secondary = s < 2;
    add_spring(car.stiffness, secondary ? k_secondary : k_primary, a[s]);
    add_spring(car.damping, secondary ? c_secondary : c_primary, a[s]);
  }

  // Gravity on the translational DOFs (z down: weight is a positive force).
  car.gravity_load[kCarbodyBounce] = carbody_mass * kGravity;
  for (int b = 0; b < 2; ++b) car.gravity_load[kBogieBounce[b]] = bogie_mass * kGravity;
  for (int axle = 0; axle < 4; ++axle) car.gravity_load[wheelset(axle)] = wheelset_mass * kGravity;
  return car;
}

HalfCarVector static_state(const HalfCar& car, const std::array<double, 4>& wheel_z) {
  return solve_bodies(car, wheel_z, car.gravity_load);
}

HalfCarVector unstrained_state(const HalfCar& car, const std::array<double, 4>& wheel_z) {
  return solve_bodies(car, wheel_z, HalfCarVector::Zero());
}

std::array<double, 4> static_wheel_loads(const HalfCar& car, const HalfCarVector& state) {
  const HalfCarVector residual = car.gravity_load - car.stiffness * state;
  std::array<double, 4> loads{};
  for (int axle = 0; axle < 4; ++axle)
    loads[static_cast<std::size_t>(axle)] = residual[half_car::wheelset(axle)];
  return loads;
}

int TrainModel::wheel_dof(int wheel) const {
  const Wheel& w = wheels.at(static_cast<std::size_t>(wheel));
  return kHalfCarDofs * w.vehicle + half_car::wheelset(w.axle);
}

std::string TrainModel::dof_name(int dof) const {
  if (dof < 0 || dof >= dofs()) return "vehicle DOF " + std::to_string(dof) + " (out of range)";
  return "vehicle " + std::to_string(dof / kHalfCarDofs) + " " + half_car::dof_name(dof % kHalfCarDofs);
}

std::vector<std::string> TrainModel::dof_names() const {
  std::vector<std::string> names;
  names.reserve(static_cast<std::size_t>(dofs()));
  for (int dof = 0; dof < dofs(); ++dof) names.push_back(dof_name(dof));
  return names;
}

TrainModel make_train(const VehicleParams& vehicle) {
  TrainModel train;
  train.model = vehicle.model;
  if (vehicle.model == VehicleModel::HalfCar) {
    if (vehicle.count < 1) {
      throw InputError("vehicle.count", std::to_string(vehicle.count), "must be >= 1");
    }
    check_vehicle_geometry(vehicle);
    train.car = make_half_car(vehicle);
    train.vehicles = vehicle.count;
  }
  train.wheels = train_wheels(vehicle);
  return train;
}

namespace {
Eigen::MatrixXd block_diagonal(const TrainModel& train, const HalfCarMatrix& block) {
  Eigen::MatrixXd matrix = Eigen::MatrixXd::Zero(train.dofs(), train.dofs());
  for (int v = 0; v < train.vehicles; ++v) {
    matrix.block<kHalfCarDofs, kHalfCarDofs>(kHalfCarDofs * v, kHalfCarDofs * v) = block;
  }
  return matrix;
}
}  // namespace

Eigen::MatrixXd train_mass(const TrainModel& train) {
  return block_diagonal(train, train.car.mass);
}
Eigen::MatrixXd train_stiffness(const TrainModel& train) {
  return block_diagonal(train, train.car.stiffness);
}
Eigen::MatrixXd train_damping(const TrainModel& train) {
  return block_diagonal(train, train.car.damping);
}
Eigen::VectorXd train_gravity_load(const TrainModel& train) {
  Eigen::VectorXd load(train.dofs());
  for (int v = 0; v < train.vehicles; ++v)
    load.segment<kHalfCarDofs>(kHalfCarDofs * v) = train.car.gravity_load;
  return load;
}

}  // namespace dati::model
