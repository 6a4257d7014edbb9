// A support that varies along the line is carried in the step's operators as a per-sleeper
// correction to the base elements' rows (solver/sparse_ops.hpp, SupportCorrection): every product
// equals the direct assembly of the track's own elements (SymmetricSparse::from_elements) to
// round-off, for each kind of key, with track defects (factors, a hanging sleeper) and beam
// sleepers; the time step's products (prepare, advance and its windowed form, the
// generalized-alpha internal forces, the mass-damping column) too; and the operators' bytes do not
// grow with the track.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <random>
#include <vector>

#include "model/track.hpp"
#include "solver/dynamic_system.hpp"
#include "solver/linear_solver.hpp"
#include "solver/sparse_ops.hpp"
#include "solver/time_integrator.hpp"

namespace dati::solver {
namespace {

using model::SupportKey;

constexpr MatrixCoefficients kStiffness{1.0, 0.0, 0.0};
constexpr MatrixCoefficients kDamping{0.0, 1.0, 0.0};
constexpr MatrixCoefficients kMass{0.0, 0.0, 1.0};

model::Config base_config(std::int64_t sleepers = 60) {
  model::Config config;
  config.track.sleepers = sleepers;
  return config;
}

/// A zone with ramps over sleepers ~10 .. 30 setting `zone_keys`, and a lognormal field on
/// `field_key` over the whole track.
void vary(model::Config& config, std::vector<std::pair<SupportKey, double>> zone_keys, SupportKey field_key) {
  const double s = config.track.sleeper_spacing;
  model::ZoneParams zone;
  zone.name = "zone.1";
  zone.start = 10 * s;
  zone.end = 30 * s;
  zone.ramp_in = 3 * s;
  zone.ramp_out = 2 * s;
  zone.values = std::move(zone_keys);
  config.zones.push_back(zone);
  model::SupportFieldParams field;
  field.name = "field.1";
  field.key = field_key;
  field.cov = 0.3;
  field.correlation_length = 2.0;
  field.seed = 5;
  config.fields.push_back(field);
}

/// A fastening defect (factors 0.5, 0.25) at sleeper 12 and a weak ballast (0.3, 2) at 20.
void add_factor_defects(model::Config& config) {
  model::TrackDefectParams fastening;
  fastening.name = "defect.1";
  fastening.type = model::TrackDefectType::Fastening;
  fastening.sleeper = 12;
  fastening.stiffness_factor = 0.5;
  fastening.damping_factor = 0.25;
  config.defects.push_back(fastening);
  model::TrackDefectParams ballast;
  ballast.name = "defect.2";
  ballast.type = model::TrackDefectType::Ballast;
  ballast.sleeper = 20;
  ballast.stiffness_factor = 0.3;
  ballast.damping_factor = 2.0;
  config.defects.push_back(ballast);
  model::TrackDefectParams formation;
  formation.name = "defect.3";
  formation.type = model::TrackDefectType::Formation;
  formation.sleeper = 20;
  formation.stiffness_factor = 0.7;
  formation.damping_factor = 1.5;
  config.defects.push_back(formation);
}

std::vector<double> random_vector(std::size_t n, unsigned seed) {
  std::mt19937_64 generator(seed);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  std::vector<double> x(n);
  for (double& value : x) value = uniform(generator);
  return x;
}

double largest_magnitude(const std::vector<double>& x) {
  double largest = 0.0;
  for (const double value : x) largest = std::max(largest, std::abs(value));
  return largest;
}

/// Every product of `corrected` equals the direct assembly's (`direct`) to round-off.
void expect_same_operators(const SymmetricSparse& corrected, const SymmetricSparse& direct) {
  ASSERT_EQ(corrected.size(), direct.size());
  ASSERT_EQ(corrected.matrices(), direct.matrices());
  EXPECT_GE(corrected.bandwidth(), direct.bandwidth());
  const DofIndex n = direct.size();
  const int count = direct.matrices();
  const auto un = static_cast<std::size_t>(n);
  // Entries of the band, each matrix.
  for (int m = 0; m < count; ++m) {
    double scale = 0.0;
    for (DofIndex i = 0; i < n; ++i) scale = std::max(scale, std::abs(direct.entry(m, i, i)));
    for (DofIndex i = 0; i < n; ++i) {
      for (DofIndex j = i; j < std::min(n, i + corrected.bandwidth() + 1); ++j) {
        ASSERT_NEAR(corrected.entry(m, i, j), direct.entry(m, i, j), 1e-13 * scale)
            << "matrix " << m << " entry (" << i << ", " << j << ")";
        ASSERT_NEAR(corrected.entry(m, j, i), direct.entry(m, i, j), 1e-13 * scale);
      }
    }
  }
  // y = sum_m A_m x_m, strided.
  std::vector<std::vector<double>> x;
  std::vector<const double*> pointers;
  for (int m = 0; m < count; ++m) x.push_back(random_vector(un, 10u + static_cast<unsigned>(m)));
  for (const auto& v : x) pointers.push_back(v.data());
  std::vector<double> y_corrected(2 * un, 7.0), y_direct(2 * un, 7.0);
  corrected.multiply(pointers.data(), y_corrected.data() + 1, 2);
  direct.multiply(pointers.data(), y_direct.data() + 1, 2);
  const double y_scale = largest_magnitude(y_direct);
  for (std::size_t i = 0; i < 2 * un; ++i) ASSERT_NEAR(y_corrected[i], y_direct[i], 1e-13 * y_scale) << i;
  for (int m = 0; m < count; ++m) {
    const double q = direct.quadratic_form(m, x[static_cast<std::size_t>(m)].data());
    EXPECT_NEAR(corrected.quadratic_form(m, x[static_cast<std::size_t>(m)].data()), q, 1e-12 * std::abs(q));
  }
  // Every column, as the visitor accumulates it.
  for (DofIndex column = 0; column < n; ++column) {
    std::vector<double> a(un * static_cast<std::size_t>(count), 0.0), b(a.size(), 0.0);
    const auto gather = [&](std::vector<double>& into) {
      return [&into, count](DofIndex row, const double* values) {
        for (int m = 0; m < count; ++m)
          into[static_cast<std::size_t>(row) * static_cast<std::size_t>(count) +
               static_cast<std::size_t>(m)] += values[m];
      };
    };
    corrected.for_each_in_column(column, gather(a));
    direct.for_each_in_column(column, gather(b));
    const double scale = std::max(largest_magnitude(b), 1e-300);
    for (std::size_t k = 0; k < a.size(); ++k) ASSERT_NEAR(a[k], b[k], 1e-13 * scale) << "column " << column;
  }
  if (count == 2) {
    const std::vector<double> u = random_vector(un, 1), v = random_vector(un, 2), acc = random_vector(un, 3);
    const double* state[3] = {u.data(), v.data(), acc.data()};
    const double coefficients[6] = {4e8, 4e4, 1.0, 2e4, 1.0, 2.5e-5};
    std::vector<double> ya(3 * un, 5.0), yb(3 * un, 5.0);
    corrected.multiply_combination(state, 3, coefficients, ya.data(), 3, 2);
    direct.multiply_combination(state, 3, coefficients, yb.data(), 3, 2);
    const double scale = largest_magnitude(yb);
    for (std::size_t i = 0; i < 3 * un; ++i) ASSERT_NEAR(ya[i], yb[i], 1e-13 * scale) << i;
  }
}

/// The corrected operators of `config`'s track against the direct assembly, for the step's sets
/// {M, C} and {K, C} and all three; `corrected` says whether the correction is taken.
void expect_corrected_equals_direct(const model::Config& config, bool corrected = true) {
  const model::Track track(config);
  ASSERT_EQ(SupportCorrection::carries(track), corrected);
  for (const std::vector<MatrixCoefficients>& set :
       {std::vector<MatrixCoefficients>{kMass, kDamping},
        std::vector<MatrixCoefficients>{kStiffness, kDamping},
        std::vector<MatrixCoefficients>{kStiffness, kDamping, kMass},
        std::vector<MatrixCoefficients>{{1.0, 2e-3, 4e6}}}) {
    SCOPED_TRACE(set.size());
    const SymmetricSparse a = SymmetricSparse::from_track(track, set);
    const SymmetricSparse b = SymmetricSparse::from_elements(track, set);
    expect_same_operators(a, b);
  }
}

TEST(SupportCorrection, AStiffnessKeyAsTheGeneralizedAlphaStepKeepsIt) {
  model::Config config = base_config();
  vary(config, {{SupportKey::PadStiffness, 60e6}, {SupportKey::FormationStiffness, 40e6}},
       SupportKey::BallastStiffness);
  add_factor_defects(config);
  expect_corrected_equals_direct(config);
  // Newmark's M, C do not read a stiffness: no term, and the base rows alone are the operators.
  const model::Track track(config);
  const MatrixCoefficients mc[2] = {kMass, kDamping};
  EXPECT_TRUE(SymmetricSparse::from_track(track, mc).correction().empty());
  const MatrixCoefficients kc[2] = {kStiffness, kDamping};
  EXPECT_FALSE(SymmetricSparse::from_track(track, kc).correction().empty());
}

TEST(SupportCorrection, DampingKeys) {
  model::Config config = base_config();
  vary(config, {{SupportKey::PadDamping, 30e3}, {SupportKey::FormationDamping, 10e3}},
       SupportKey::BallastDamping);
  add_factor_defects(config);
  expect_corrected_equals_direct(config);
}

TEST(SupportCorrection, MassKeys) {
  model::Config config = base_config();
  vary(config, {{SupportKey::SleeperMass, 300.0}}, SupportKey::BallastMass);
  expect_corrected_equals_direct(config);
}

TEST(SupportCorrection, ShearKeysWithAndWithoutUniformShear) {
  model::Config config = base_config();
  config.ballast.shear_stiffness = 7.8e7;
  config.ballast.shear_damping = 8e4;
  vary(config, {{SupportKey::BallastShearDamping, 2e4}}, SupportKey::BallastShearStiffness);
  expect_corrected_equals_direct(config);
  // No shear on the uniform track: the base has no shear entries, the correction adds them all.
  model::Config zone_only = base_config();
  model::ZoneParams zone;
  zone.name = "zone.1";
  zone.start = 5 * zone_only.track.sleeper_spacing;
  zone.end = 25 * zone_only.track.sleeper_spacing;
  zone.values = {{SupportKey::BallastShearStiffness, 5e7}, {SupportKey::BallastShearDamping, 3e4}};
  zone_only.zones.push_back(zone);
  expect_corrected_equals_direct(zone_only);
}

TEST(SupportCorrection, AHangingSleeperInAVaryingBallastHasNoBallastCorrection) {
  model::Config config = base_config();
  vary(config, {{SupportKey::BallastDamping, 90e3}, {SupportKey::PadStiffness, 200e6}},
       SupportKey::BallastStiffness);
  model::TrackDefectParams hanging;
  hanging.name = "defect.1";
  hanging.type = model::TrackDefectType::HangingSleeper;
  hanging.sleeper = 15;  // inside the zone, on the field
  hanging.gap = 1e-3;
  config.defects.push_back(hanging);
  model::TrackDefectParams second = hanging;
  second.name = "defect.2";
  second.sleeper = 40;
  config.defects.push_back(second);
  expect_corrected_equals_direct(config);
}

TEST(SupportCorrection, BeamSleepersCarryAllButTheBallastKeys) {
  model::Config config = base_config(30);
  config.sleeper.model = model::SleeperModel::Beam;
  vary(config, {{SupportKey::PadDamping, 30e3}, {SupportKey::FormationStiffness, 40e6}},
       SupportKey::PadStiffness);
  expect_corrected_equals_direct(config);
  // A varying foundation is spread over the sleeper beam elements: the direct assembly.
  model::Config foundation = base_config(30);
  foundation.sleeper.model = model::SleeperModel::Beam;
  vary(foundation, {{SupportKey::PadStiffness, 60e6}}, SupportKey::BallastStiffness);
  expect_corrected_equals_direct(foundation, false);
}

TEST(SupportCorrection, AUniformTrackHasNone) {
  const model::Track track(base_config());
  EXPECT_FALSE(SupportCorrection::carries(track));
  const MatrixCoefficients kc[2] = {kStiffness, kDamping};
  EXPECT_TRUE(SymmetricSparse::from_track(track, kc).correction().empty());
}

// The operators' bytes: the uniform track's plus a constant, whatever the track's length (direct
// assembly: every varied row a pattern of its own).
TEST(SupportCorrection, TheOperatorsDoNotGrowPerSleeper) {
  const auto bytes_above_uniform = [](std::int64_t sleepers, SupportKey key, bool direct) {
    model::Config uniform = base_config(sleepers);
    uniform.ballast.shear_stiffness = 7.8e7;
    uniform.ballast.shear_damping = 8e4;
    model::Config varied = uniform;
    model::SupportFieldParams field;
    field.name = "field.1";
    field.key = key;
    field.cov = 0.2;
    varied.fields.push_back(field);
    const model::Track uniform_track(uniform), varied_track(varied);
    const MatrixCoefficients mc[2] = {kMass, kDamping};
    const SymmetricSparse u = SymmetricSparse::from_track(uniform_track, mc);
    const SymmetricSparse v = direct ? SymmetricSparse::from_elements(varied_track, mc)
                                     : SymmetricSparse::from_track(varied_track, mc);
    if (!direct) {
      EXPECT_EQ(v.patterns(), u.patterns());
      EXPECT_FALSE(v.correction().empty());
    }
    return static_cast<double>(v.bytes()) - static_cast<double>(u.bytes());
  };
  for (const SupportKey key : {SupportKey::BallastDamping, SupportKey::PadDamping, SupportKey::SleeperMass,
                               SupportKey::BallastShearDamping}) {
    const double small = bytes_above_uniform(200, key, false), large = bytes_above_uniform(4000, key, false);
    EXPECT_EQ(small, large);
    EXPECT_LT(large, 512.0);
    EXPECT_GT(bytes_above_uniform(4000, key, true), 30.0 * 3800);  // what the direct assembly holds
  }
}

/// The time step's products on a varied track against the direct assembly.
class SupportCorrectionStep : public ::testing::Test {
 protected:
  void SetUp() override {
    config_ = base_config(80);
    config_.ballast.shear_stiffness = 7.8e7;
    vary(config_,
         {{SupportKey::PadDamping, 30e3}, {SupportKey::BallastMass, 900.0}, {SupportKey::PadStiffness, 60e6}},
         SupportKey::BallastDamping);
    model::SupportFieldParams shear;
    shear.name = "field.2";
    shear.key = SupportKey::BallastShearStiffness;
    shear.seed = 9;
    config_.fields.push_back(shear);
    add_factor_defects(config_);
    track_ = std::make_unique<model::Track>(config_);
    solver_ = make_linear_solver(config_.solver);
    integrator_ = std::make_unique<GeneralizedAlpha>(1e-4, 0.8);
    stepper_ = std::make_unique<TrackStepper>(*track_, *solver_, *integrator_, 0);
    const MatrixCoefficients mc[2] = {kMass, kDamping}, kc[2] = {kStiffness, kDamping};
    mass_damping_ = SymmetricSparse::from_elements(*track_, mc);
    stiffness_damping_ = SymmetricSparse::from_elements(*track_, kc);
    ASSERT_FALSE(stepper_->mass_and_damping().correction().empty());
  }
  std::size_t n() const { return static_cast<std::size_t>(track_->dofs().size()); }
  /// M (m_u u + m_v v + m_a a) + C (c_u u + ...) of the direct assembly.
  std::vector<double> expected_rhs() const {
    const StepCoefficients& c = stepper_->coefficients();
    std::vector<double> x_m(n()), x_c(n()), y(n());
    for (std::size_t i = 0; i < n(); ++i) {
      const double u = stepper_->displacement()[i], v = stepper_->velocity()[i],
                   a = stepper_->acceleration()[i];
      x_m[i] = c.m_u * u + c.m_v * v + c.m_a * a;
      x_c[i] = c.c_u * u + c.c_v * v + c.c_a * a;
    }
    const double* x[2] = {x_m.data(), x_c.data()};
    mass_damping_.multiply(x, y.data());
    return y;
  }
  void expect_rhs(const std::vector<double>& expected, std::size_t first, std::size_t end) const {
    const double scale = largest_magnitude(expected);
    ASSERT_GT(scale, 0.0);
    for (std::size_t i = first; i < end; ++i)
      ASSERT_NEAR(stepper_->rhs()(static_cast<Eigen::Index>(i), 0), expected[i], 1e-12 * scale) << i;
  }
  /// advance_range on [first, end) against the direct assembly's product of the new state.
  void advance_on(std::size_t first, std::size_t end, std::size_t bandwidth);
  /// u, v, a random on [first, end), zero elsewhere.
  void set_state(std::size_t first, std::size_t end) {
    const std::vector<double> u = random_vector(n(), 21), v = random_vector(n(), 22),
                              a = random_vector(n(), 23);
    for (std::size_t i = 0; i < n(); ++i) {
      const bool in = i >= first && i < end;
      stepper_->displacement()[i] = in ? 1e-3 * u[i] : 0.0;
      stepper_->velocity()[i] = in ? 1e-1 * v[i] : 0.0;
      stepper_->acceleration()[i] = in ? 10.0 * a[i] : 0.0;
    }
  }

  model::Config config_;
  std::unique_ptr<model::Track> track_;
  std::unique_ptr<LinearSolver> solver_;
  std::unique_ptr<GeneralizedAlpha> integrator_;
  std::unique_ptr<TrackStepper> stepper_;
  SymmetricSparse mass_damping_, stiffness_damping_;
};

TEST_F(SupportCorrectionStep, PrepareAndAdvance) {
  set_state(0, n());
  stepper_->prepare();
  expect_rhs(expected_rhs(), 0, n());
  // advance: a "solution" u_free, then the next right-hand side from the updated state.
  const std::vector<double> solution = random_vector(n(), 31);
  for (std::size_t i = 0; i < n(); ++i) stepper_->rhs()(static_cast<Eigen::Index>(i), 0) = 1e-3 * solution[i];
  ASSERT_TRUE(stepper_->advance(nullptr));
  expect_rhs(expected_rhs(), 0, n());
}

TEST_F(SupportCorrectionStep, AdvanceOnAWindow) {
  const auto bandwidth = static_cast<std::size_t>(stepper_->bandwidth());
  for (std::size_t shift = 0; shift < 4; ++shift) {  // window ends at each DOF of a support
    SCOPED_TRACE(shift);
    advance_on(n() / 4 + shift, 3 * n() / 4 + 3 * shift, bandwidth);
  }
}

void SupportCorrectionStep::advance_on(std::size_t first, std::size_t end, std::size_t bandwidth) {
  set_state(first + bandwidth, end - bandwidth);
  // Rows outside [first, end) hold a sentinel, which the pass must not touch.
  constexpr double kUntouched = 7.0;
  stepper_->rhs().setConstant(kUntouched);
  stepper_->rhs()
      .middleRows(static_cast<Eigen::Index>(first), static_cast<Eigen::Index>(end - first))
      .setZero();
  const std::vector<double> solution = random_vector(n(), 32);
  for (std::size_t i = first + bandwidth; i < end - bandwidth; ++i)
    stepper_->rhs()(static_cast<Eigen::Index>(i), 0) = 1e-3 * solution[i];
  ASSERT_TRUE(stepper_->advance_range(nullptr, static_cast<DofIndex>(first), static_cast<DofIndex>(end)));
  for (std::size_t i = 0; i < n(); ++i) {
    if (i >= first && i < end) continue;
    ASSERT_EQ(stepper_->displacement()[i], 0.0);
    ASSERT_EQ(stepper_->rhs()(static_cast<Eigen::Index>(i), 0), kUntouched) << i;
  }
  expect_rhs(expected_rhs(), first, end);
}

TEST_F(SupportCorrectionStep, InternalForcesAndTheMassDampingColumn) {
  const std::size_t first = n() / 3, end = 2 * n() / 3;
  set_state(first, end);
  stepper_->rhs().setZero();
  const double weight = 0.25;
  stepper_->subtract_internal_forces(weight, static_cast<DofIndex>(first), static_cast<DofIndex>(end));
  std::vector<double> y(n());
  const double* x[2] = {stepper_->displacement().data(), stepper_->velocity().data()};
  stiffness_damping_.multiply(x, y.data());
  for (double& value : y) value *= -weight;
  expect_rhs(y, 0, n());
  // The mass-damping column of the rail node over a sleeper with its own pad damping and the
  // sleeper and ballast DOFs under it.
  const model::DofMap& dofs = track_->dofs();
  for (const DofIndex dof :
       {dofs.rail_deflection(dofs.rail_node_of_sleeper(12)), dofs.sleeper(20), dofs.ballast(20),
        dofs.ballast(21), dofs.rail_deflection(dofs.rail_node_of_sleeper(25))}) {
    stepper_->rhs().setZero();
    stepper_->add_mass_damping_column(dof, 3.0, 1e4, 0);
    std::vector<double> e(n(), 0.0);
    e[static_cast<std::size_t>(dof)] = 3.0;
    std::vector<double> e_c(n(), 0.0);
    e_c[static_cast<std::size_t>(dof)] = 1e4;
    const double* ex[2] = {e.data(), e_c.data()};
    std::vector<double> expected(n());
    mass_damping_.multiply(ex, expected.data());
    expect_rhs(expected, 0, n());
  }
}

}  // namespace
}  // namespace dati::solver
