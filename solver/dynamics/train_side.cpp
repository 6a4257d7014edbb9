#include "solver/dynamics/train_side.hpp"

#include <algorithm>
#include <array>

#include "model/vehicle.hpp"

namespace dati::solver {

namespace {

/// start = static, half cars: each wheel on the statically deflected rail (the mean deflection over
/// its contact patch, interior included) plus the rail and wheel irregularities plus the static
/// compression delta0 = phi^-1(P); the car bodies in static equilibrium on those wheel heights.
/// Velocities and accelerations stay zero (static equilibrium: M a = F - K u = 0).
void set_static_start(const model::TrainModel& train, const model::ContactLaw& law,
                      const model::IrregularityProfile& profile,
                      const model::WheelDefectProfile& wheel_defects, std::span<const double> wheel_x,
                      std::span<const model::RailPatch> patches, std::span<const double> static_u,
                      VehicleStepper& vehicles, std::span<double> delta, std::span<double> force) {
  std::vector<double> wheel_z(train.wheels.size());
  for (std::size_t j = 0; j < train.wheels.size(); ++j) {
    const double load = train.wheels[j].static_load;
    const double rail = patch_mean(patches[j], static_u) + patches[j].interior_compliance * load;
    delta[j] = law.compression(load);
    force[j] = load;
    wheel_z[j] = rail + profile.elevation(wheel_x[j]) + wheel_defects.elevation(j, wheel_x[j]) + delta[j];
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
                    const model::WheelDefectProfile& wheel_defects, std::span<const double> wheel_x,
                    VehicleStepper& vehicles) {
  for (int v = 0; v < train.vehicles; ++v) {
    std::array<double, 4> z{};
    for (std::size_t axle = 0; axle < 4; ++axle) {
      const std::size_t j = static_cast<std::size_t>(4 * v) + axle;
      z[axle] = profile.elevation(wheel_x[j]) + wheel_defects.elevation(j, wheel_x[j]);
    }
    const model::HalfCarVector q = model::unstrained_state(train.car, z);
    const model::HalfCarVector a = train.car.mass.diagonal().cwiseInverse().cwiseProduct(
        train.car.gravity_load - train.car.stiffness * q);
    const auto offset = static_cast<std::ptrdiff_t>(model::kHalfCarDofs * v);
    std::copy(q.data(), q.data() + model::kHalfCarDofs, vehicles.displacement().begin() + offset);
    std::copy(a.data(), a.data() + model::kHalfCarDofs, vehicles.acceleration().begin() + offset);
  }
}

/// Half cars: each wheel is an unknown of the contact problem; the vehicles step with the track.
class HalfCars final : public TrainSide {
 public:
  explicit HalfCars(DynamicRun& run) : run_(run) {}
  void start(DynamicRun& run) override {
    const RunPlan& plan = run.plan();
    WheelState& wheels = run.wheels();
    if (plan.config.analysis.start == model::StartState::Static) {
      UnilateralState& unknowns = run.unilateral();
      set_static_start(plan.train, plan.law, plan.profile, plan.wheel_defects, wheels.x, wheels.patches,
                       run.track_stepper().displacement(), run.vehicles(),
                       std::span<double>(unknowns.delta).first(plan.wheels),
                       std::span<double>(unknowns.force).first(plan.wheels));
    } else {
      set_rest_start(plan.train, plan.profile, plan.wheel_defects, wheels.x, run.vehicles());
    }
    run.vehicles().set_contact_forces(run.unilateral().force.data());
  }
  void add_wheel_load(std::size_t j, std::int64_t step) override {
    run_.track_solve().add_unknown_wheel(j, step);
  }
  void prepare() override { run_.vehicles().prepare(); }
  double wheel_force(std::size_t j, const std::vector<double>& unknown_force) const override {
    return unknown_force[j];
  }
  bool advance(const double* contact_force) override { return run_.vehicles().advance(contact_force); }

 private:
  DynamicRun& run_;
};

/// Moving forces: each wheel a constant known load in the free column.
class MovingForces final : public TrainSide {
 public:
  explicit MovingForces(DynamicRun& run) : run_(run) {}
  void start(DynamicRun& /*run*/) override {}
  void add_wheel_load(std::size_t j, std::int64_t /*step*/) override {
    run_.add_wheel_column(j, 0, run_.wheels().static_load[j]);
  }
  void prepare() override {}
  double wheel_force(std::size_t j, const std::vector<double>& /*unknown_force*/) const override {
    return run_.wheels().static_load[j];
  }
  bool advance(const double* /*contact_force*/) override { return true; }

 private:
  DynamicRun& run_;
};

}  // namespace

std::unique_ptr<TrainSide> make_train_side(DynamicRun& run) {
  if (run.plan().half_car) return std::make_unique<HalfCars>(run);
  return std::make_unique<MovingForces>(run);
}

}  // namespace dati::solver
