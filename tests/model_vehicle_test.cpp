// The 10-DOF half car (paper Appendix 2, matrices derived from the spring energies) and trains of
// half cars.
#include "model/vehicle.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <random>

#include "model/conventions.hpp"

namespace dati::model {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

using namespace half_car;

// Round-off bound for sums of a few products of O(1e6) entries: relative 1e-14 is ~50 epsilon.
constexpr double kRoundOff = 1e-14;

TEST(HalfCar, MatricesAreSymmetricAndMassIsDiagonalHalved) {
  const VehicleParams params;
  const HalfCar car = make_half_car(params);
  EXPECT_LE((car.stiffness - car.stiffness.transpose()).norm(), kRoundOff * car.stiffness.norm());
  EXPECT_LE((car.damping - car.damping.transpose()).norm(), kRoundOff * car.damping.norm());
  // Mass: exactly the halved whole-vehicle values on the diagonal, nothing else.
  const double expected[kHalfCarDofs] = {params.carbody_mass / 2,  params.carbody_pitch_inertia / 2,
                                         params.bogie_mass / 2,    params.bogie_pitch_inertia / 2,
                                         params.bogie_mass / 2,    params.bogie_pitch_inertia / 2,
                                         params.wheelset_mass / 2, params.wheelset_mass / 2,
                                         params.wheelset_mass / 2, params.wheelset_mass / 2};
  for (int i = 0; i < kHalfCarDofs; ++i) {
    for (int j = 0; j < kHalfCarDofs; ++j)
      EXPECT_EQ(car.mass(i, j), i == j ? expected[i] : 0.0) << i << "," << j;
  }
  EXPECT_DOUBLE_EQ(car.half_bogie_spacing, params.bogie_spacing / 2);
  EXPECT_DOUBLE_EQ(car.half_wheelbase, params.wheelbase / 2);
}

// The quadratic form of K must be the suspension's potential energy written out spring by spring
// with named displacements (z down, pitch nose-down: a point s ahead of a body centre moves z + s psi).
TEST(HalfCar, StiffnessIsTheSpringEnergy) {
  const VehicleParams params;
  const HalfCar car = make_half_car(params);
  const double kt = params.secondary_stiffness / 2, kw = params.primary_stiffness / 2;
  const double lc = params.bogie_spacing / 2, lt = params.wheelbase / 2;
  std::mt19937 random(7);
  std::uniform_real_distribution<double> uniform(-1e-2, 1e-2);
  for (int trial = 0; trial < 20; ++trial) {
    HalfCarVector q;
    for (int i = 0; i < kHalfCarDofs; ++i) q[i] = uniform(random);
    const double zc = q[kCarbodyBounce], pc = q[kCarbodyPitch];
    const double zt1 = q[kBogieBounce[0]], pt1 = q[kBogiePitch[0]];
    const double zt2 = q[kBogieBounce[1]], pt2 = q[kBogiePitch[1]];
    const double zw1 = q[wheelset(0)], zw2 = q[wheelset(1)], zw3 = q[wheelset(2)], zw4 = q[wheelset(3)];
    const auto sq = [](double e) { return e * e; };
    const double energy = 0.5 * kt * (sq(zc + lc * pc - zt1) + sq(zc - lc * pc - zt2)) +
                          0.5 * kw * (sq(zt1 + lt * pt1 - zw1) + sq(zt1 - lt * pt1 - zw2)) +
                          0.5 * kw * (sq(zt2 + lt * pt2 - zw3) + sq(zt2 - lt * pt2 - zw4));
    EXPECT_NEAR(0.5 * q.dot(car.stiffness * q), energy, 1e-12 * energy);
  }
}

// Sign check against the paper's typo: pitching the carbody nose-down compresses the front secondary
// spring (pushing bogie 1 down, +z) and stretches the rear one (pulling bogie 2 up).
TEST(HalfCar, CarbodyPitchSigns) {
  const VehicleParams params;
  const HalfCar car = make_half_car(params);
  HalfCarVector q = HalfCarVector::Zero();
  q[kCarbodyPitch] = 1e-3;
  const HalfCarVector force_on_bodies = -car.stiffness * q;  // spring forces, + down
  const double kt = params.secondary_stiffness / 2, lc = params.bogie_spacing / 2;
  EXPECT_NEAR(force_on_bodies[kBogieBounce[0]], +kt * lc * 1e-3, kRoundOff * kt * lc);
  EXPECT_NEAR(force_on_bodies[kBogieBounce[1]], -kt * lc * 1e-3, kRoundOff * kt * lc);
  EXPECT_NEAR(force_on_bodies[kCarbodyBounce], 0.0, kRoundOff * kt * lc);
  // Bogie pitch nose-down loads its front wheelset down and lifts the rear one.
  q.setZero();
  q[kBogiePitch[1]] = 1e-3;
  const double kw = params.primary_stiffness / 2, lt = params.wheelbase / 2;
  const HalfCarVector f2 = -car.stiffness * q;
  EXPECT_NEAR(f2[wheelset(2)], +kw * lt * 1e-3, kRoundOff * kw * lt);
  EXPECT_NEAR(f2[wheelset(3)], -kw * lt * 1e-3, kRoundOff * kw * lt);
}

// The free vehicle's zero-energy modes: 10 DOFs and 6 independent springs leave exactly 4, namely
// bounce and pitch of the whole car, and each bogie pitching rigidly with its two wheelsets (the
// primary springs see no compression) -- in K and, with the same layout, in C.
TEST(HalfCar, FreeVehicleZeroEnergyModes) {
  const VehicleParams params;
  const HalfCar car = make_half_car(params);
  const double lc = car.half_bogie_spacing, lt = car.half_wheelbase;
  HalfCarVector bounce = HalfCarVector::Zero(), pitch = HalfCarVector::Zero();
  for (int dof : {kCarbodyBounce, kBogieBounce[0], kBogieBounce[1], wheelset(0), wheelset(1), wheelset(2),
                  wheelset(3)}) {
    bounce[dof] = 1.0;
  }
  pitch[kCarbodyPitch] = pitch[kBogiePitch[0]] = pitch[kBogiePitch[1]] = 1.0;
  pitch[kBogieBounce[0]] = lc;
  pitch[kBogieBounce[1]] = -lc;
  pitch[wheelset(0)] = lc + lt;
  pitch[wheelset(1)] = lc - lt;
  pitch[wheelset(2)] = -lc + lt;
  pitch[wheelset(3)] = -lc - lt;
  std::array<HalfCarVector, 2> bogie_pitch;
  for (int b = 0; b < 2; ++b) {
    HalfCarVector& mode = bogie_pitch[static_cast<std::size_t>(b)];
    mode.setZero();
    mode[kBogiePitch[b]] = 1.0;
    mode[wheelset(2 * b)] = lt;
    mode[wheelset(2 * b + 1)] = -lt;
  }
  for (const HalfCarMatrix* m : {&car.stiffness, &car.damping}) {
    // |M v| <= ~10 eps |M| |v|: a relative bound of 1e-14 on sums of three or four products.
    for (const HalfCarVector* mode : {&bounce, &pitch, &bogie_pitch[0], &bogie_pitch[1]}) {
      EXPECT_LE((*m * *mode).norm(), kRoundOff * m->norm() * mode->norm());
    }
    const Eigen::SelfAdjointEigenSolver<HalfCarMatrix> eigen(*m);
    const auto& values = eigen.eigenvalues();  // ascending
    // Four zeros (to the eigen solver's round-off, 1e-12 of the largest), six clearly positive.
    for (int i = 0; i < 4; ++i) EXPECT_LE(std::abs(values[i]), 1e-12 * values[kHalfCarDofs - 1]);
    EXPECT_GT(values[4], 1e-3 * values[kHalfCarDofs - 1]);
  }
}

// Under gravity with the wheelsets held, every wheel carries model/train's static load, whatever the
// wheel heights (the half car is statically determinate); the spring deflections are the lever rule's.
TEST(HalfCar, StaticEquilibriumGivesTheTrainStaticLoads) {
  const VehicleParams params;
  const HalfCar car = make_half_car(params);
  const std::vector<Wheel> wheels = train_wheels(params);
  ASSERT_EQ(wheels.size(), 4u);
  for (const std::array<double, 4>& wheel_z :
       {std::array<double, 4>{0.0, 0.0, 0.0, 0.0}, std::array<double, 4>{1e-3, -2e-3, 0.5e-3, 3e-3}}) {
    const HalfCarVector q = static_state(car, wheel_z);
    const std::array<double, 4> loads = static_wheel_loads(car, q);
    for (int axle = 0; axle < 4; ++axle) {
      // Round-off of a 6x6 Cholesky solve with condition ~1e3: relative 1e-11 is generous.
      EXPECT_NEAR(loads[static_cast<std::size_t>(axle)], wheels[static_cast<std::size_t>(axle)].static_load,
                  1e-11 * wheels[0].static_load);
      EXPECT_EQ(q[wheelset(axle)], wheel_z[static_cast<std::size_t>(axle)]);
    }
    // Secondary springs carry half the (halved) carbody weight each; primaries half of
    // (carbody share + bogie) each.
    const double kt = params.secondary_stiffness / 2, kw = params.primary_stiffness / 2;
    const double secondary_force = 0.5 * (params.carbody_mass / 2) * kGravity;
    const double primary_force = 0.5 * (secondary_force + params.bogie_mass / 2 * kGravity);
    const double lc = car.half_bogie_spacing, lt = car.half_wheelbase;
    const double front_secondary = q[kCarbodyBounce] + lc * q[kCarbodyPitch] - q[kBogieBounce[0]];
    const double rear_primary = q[kBogieBounce[1]] - lt * q[kBogiePitch[1]] - q[wheelset(3)];
    EXPECT_NEAR(front_secondary, secondary_force / kt, 1e-11 * secondary_force / kt);
    EXPECT_NEAR(rear_primary, primary_force / kw, 1e-11 * primary_force / kw);
  }
  // The default ICE2 gives the paper's 97.85 kN.
  EXPECT_NEAR(wheels[0].static_load, 97.85e3, 0.01e3);
}

TEST(HalfCar, UnstrainedStateHasNoSpringForce) {
  const HalfCar car = make_half_car(VehicleParams{});
  const HalfCarVector q = unstrained_state(car, {1e-3, 2e-3, -1e-3, 0.0});
  EXPECT_LE((car.stiffness * q).norm(), 1e-9 * car.stiffness.norm() * q.norm());
}

TEST(HalfCar, InvalidParametersNameTheKey) {
  VehicleParams params;
  params.bogie_pitch_inertia = 0.0;
  EXPECT_THAT([&] { make_half_car(params); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("vehicle.bogie_pitch_inertia = 0")));
  params = VehicleParams{};
  params.primary_damping = -1.0;
  EXPECT_THROW(make_half_car(params), std::invalid_argument);
}

TEST(Train, BlockDiagonalVehiclesAndWheelDofs) {
  VehicleParams params;
  params.count = 3;
  const TrainModel train = make_train(params);
  ASSERT_EQ(train.vehicles, 3);
  ASSERT_EQ(train.dofs(), 30);
  ASSERT_EQ(train.wheels.size(), 12u);
  const double axle_offset[4] = {0.0, params.wheelbase, params.bogie_spacing,
                                 params.bogie_spacing + params.wheelbase};
  for (int w = 0; w < 12; ++w) {
    EXPECT_EQ(train.wheel_dof(w), 10 * (w / 4) + 6 + w % 4);
    EXPECT_DOUBLE_EQ(train.wheels[static_cast<std::size_t>(w)].offset,
                     (w / 4) * params.length + axle_offset[w % 4]);
  }
  const Eigen::MatrixXd k = train_stiffness(train);
  EXPECT_EQ(k.block(10, 20, 10, 10).norm(), 0.0);
  EXPECT_EQ((k.block(20, 20, 10, 10) - train.car.stiffness).norm(), 0.0);
  EXPECT_EQ(train_mass(train).trace(), 3 * train.car.mass.trace());
  EXPECT_EQ(train_gravity_load(train).sum(), 3 * train.car.gravity_load.sum());
  EXPECT_EQ(train.dof_name(17), "vehicle 1 wheelset 2");
  EXPECT_EQ(train.dof_names().front(), "vehicle 0 carbody bounce");
}

TEST(Train, MovingForceHasNoVehicleDofs) {
  VehicleParams params;
  params.model = VehicleModel::MovingForce;
  params.wheel_loads = {80e3, 90e3};
  params.wheel_offsets = {0.0, 2.5};
  const TrainModel train = make_train(params);
  EXPECT_EQ(train.dofs(), 0);
  ASSERT_EQ(train.wheels.size(), 2u);
  EXPECT_EQ(train.wheels[1].static_load, 90e3);
}

TEST(Train, OverlappingVehiclesAreRejected) {
  VehicleParams params;
  params.count = 2;
  params.length = 10.0;
  EXPECT_THROW(make_train(params), std::invalid_argument);
}

}  // namespace
}  // namespace dati::model
