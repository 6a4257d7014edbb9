// The static analysis (solver/static_analysis.cpp): the train's static wheel loads at their start
// positions, K u = F, against the discrete-support reference of docs/validation.md (Hetényi), static
// equilibrium, the interior compliance of a loaded element, and the three solvers against each other.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "model/track.hpp"
#include "solver/analysis.hpp"
#include "solver/linear_solver.hpp"

namespace dati::solver {
namespace {

/// Records what the analysis hands over, and in which order.
class CollectingSink : public ResultSink {
 public:
  void begin(const RunLayout& run_layout) override {
    calls += "begin ";
    layout = run_layout;
  }
  void static_field(const TrackField& deflected) override {
    calls += "static_field ";
    field = deflected;
  }
  void step(const StepRecord&) override { calls += "step "; }
  void envelopes(const Envelopes&) override { calls += "envelopes "; }
  void end(const RunSummary& run_summary) override {
    calls += "end";
    summary = run_summary;
  }
  std::string calls;
  RunLayout layout;
  TrackField field;
  RunSummary summary;
};

struct StaticResult {
  CollectingSink sink;
  RunSummary summary;
};

StaticResult run_static(const model::Config& config) {
  const model::Track track(config);
  auto solver = make_linear_solver(config.solver);
  StaticResult result;
  result.summary = run_static_analysis(config, track, *solver, result.sink);
  return result;
}

/// The discrete-support reference (docs/validation.md, "Static deflection vs Hetényi"):
/// Euler-Bernoulli rail EI = 2.1e11 x 3.055e-5 N m^2 on supports of series stiffness K = 60 MN/m
/// every a = 0.6 m, one load P = 100 kN at x_load.
model::Config discrete_support_case(double x_load) {
  model::Config c;
  c.analysis.type = model::AnalysisType::Static;
  c.track.sleepers = 101;
  c.track.sleeper_spacing = 0.6;
  c.track.elements_per_bay = 2;
  c.rail.beam = model::BeamTheory::EulerBernoulli;
  c.rail.youngs_modulus = 2.1e11;
  c.rail.second_moment = 3.055e-5;
  // Pad, ballast and formation in series: 1 / (3 / 180 MN/m) = 60 MN/m.
  c.pad.stiffness = 180e6;
  c.ballast.stiffness = 180e6;
  c.formation.stiffness = 180e6;
  c.vehicle.model = model::VehicleModel::MovingForce;
  c.vehicle.wheel_loads = {100e3};
  c.vehicle.wheel_offsets = {0.0};
  c.vehicle.start_position = x_load;
  c.solver.type = model::SolverType::Band;
  return c;
}

// The reference values are given to 4 significant digits (0.6991 mm, 0.7087 mm): the tolerance is
// half a unit of the last digit, 0.05 um. The model itself is exact here to round-off: cubic
// Euler-Bernoulli elements are exact for point loads at nodes between discrete springs, and the
// semi-infinite ends sit 30 m (42 / beta) from the load, where the deflection line has decayed by
// e^-42.
constexpr double kReferenceTolerance = 0.05e-6;

TEST(SolverStatic, LoadOverASupportMatchesTheDiscreteSupportReference) {
  // Sleeper 50 (the middle sleeper of 101) at x = 30 m.
  const StaticResult r = run_static(discrete_support_case(30.0));
  EXPECT_NEAR(r.summary.maxima.probe[static_cast<int>(Probe::RailSupport)].displacement, 0.6991e-3,
              kReferenceTolerance);
  // The same value in the field: the rail node over sleeper 50 is node 100.
  EXPECT_NEAR(r.sink.field.rail[100], 0.6991e-3, kReferenceTolerance);
  EXPECT_EQ(*std::max_element(r.sink.field.rail.begin(), r.sink.field.rail.end()), r.sink.field.rail[100]);
}

TEST(SolverStatic, LoadAtMidSpanMatchesTheDiscreteSupportReference) {
  // Mid-span of the bay after the middle sleeper: the rail_midspan probe is under the load.
  const StaticResult r = run_static(discrete_support_case(30.3));
  EXPECT_NEAR(r.summary.maxima.probe[static_cast<int>(Probe::RailMidspan)].displacement, 0.7087e-3,
              kReferenceTolerance);
  EXPECT_DOUBLE_EQ(r.sink.layout.probe_midspan_x, 30.3);
}

TEST(SolverStatic, TheFormationCarriesTheWholeLoad) {
  // Static equilibrium: the formation springs' forces sum to the applied load. The semi-infinite
  // ends, 30 m away, carry a fraction ~e^-42 of it; 1e-9 relative covers the round-off of summing
  // 101 terms.
  const model::Config c = discrete_support_case(30.0);
  const StaticResult r = run_static(c);
  double formation_force = 0.0;
  for (const double z_b : r.sink.field.ballast) formation_force += c.formation.stiffness * z_b;
  EXPECT_NEAR(formation_force, 100e3, 1e-9 * 100e3);
  // And the probe forces: pad and ballast carry the same force at a static support.
  EXPECT_NEAR(r.summary.maxima.rail_sleeper_force, r.summary.maxima.sleeper_ballast_force,
              1e-9 * r.summary.maxima.rail_sleeper_force);
  const double z_b = r.sink.field.ballast[50];
  EXPECT_NEAR(r.summary.maxima.sleeper_ballast_force, c.formation.stiffness * z_b,
              1e-9 * c.formation.stiffness * z_b);
}

TEST(SolverStatic, InteriorComplianceGivesTheDeflectionUnderALoadInsideAnElement) {
  // Timoshenko rail (the paper's), load at mid-bay. With one element per bay the load is inside an
  // element: the deflection under it is the interpolated nodal value plus the element's interior
  // compliance times the load; with two elements per bay the point is a node. Both are exact for
  // statics (Friedman-Kosmatka element, static condensation), so they agree to round-off: 1e-9
  // relative allows for the conditioning of K (~1e6) times machine epsilon with margin.
  model::Config c;
  c.analysis.type = model::AnalysisType::Static;
  c.track.sleepers = 101;
  c.vehicle.model = model::VehicleModel::MovingForce;
  c.vehicle.wheel_loads = {100e3};
  c.vehicle.wheel_offsets = {0.0};
  c.vehicle.start_position = 50 * c.track.sleeper_spacing + 0.5 * c.track.sleeper_spacing;
  c.solver.type = model::SolverType::Band;
  c.track.elements_per_bay = 1;
  const double one = run_static(c).summary.maxima.probe[static_cast<int>(Probe::RailMidspan)].displacement;
  c.track.elements_per_bay = 2;
  const double two = run_static(c).summary.maxima.probe[static_cast<int>(Probe::RailMidspan)].displacement;
  EXPECT_NEAR(one, two, 1e-9 * two);
  EXPECT_GT(two, 0.0);
}

TEST(SolverStatic, ThePapersCoachStandsOnItsStaticWheelLoads) {
  model::Config c;  // the paper's case: ICE2 half car, Table 1
  c.analysis.type = model::AnalysisType::Static;
  c.solver.type = model::SolverType::Band;
  const StaticResult r = run_static(c);
  EXPECT_EQ(r.sink.calls, "begin static_field end");
  // 9975 kg per wheel on one rail (49500/8 + 10750/4 + 2200/2) x 9.81 m/s^2; exact in binary to
  // within a few ulp.
  EXPECT_NEAR(r.sink.layout.static_wheel_load, 97854.75, 1e-9 * 97854.75);
  EXPECT_NEAR(r.summary.maxima.wheel_rail_force_max, 97854.75, 1e-9 * 97854.75);
  EXPECT_NEAR(r.summary.maxima.wheel_rail_force_min, 97854.75, 1e-9 * 97854.75);
  EXPECT_EQ(r.sink.layout.wheels, 4);
  EXPECT_EQ(r.sink.layout.analysis, model::AnalysisType::Static);
  EXPECT_EQ(r.sink.layout.probe_sleeper, 49);
  EXPECT_EQ(r.sink.layout.rail_node_x.size(), 199u);
  EXPECT_EQ(r.sink.field.rail.size(), 199u);
  EXPECT_EQ(r.sink.field.sleeper.size(), 100u);
  EXPECT_EQ(r.sink.field.ballast.size(), 100u);
  EXPECT_EQ(r.summary.status, RunStatus::Completed);
  EXPECT_EQ(r.summary.steps, 0);
  for (const auto& probe : r.summary.maxima.probe) {
    EXPECT_EQ(probe.velocity, 0.0);
    EXPECT_EQ(probe.acceleration, 0.0);
  }
  // Down (z positive) under the wheels: the largest rail deflection lies within a bay of a wheel.
  const auto peak = std::max_element(r.sink.field.rail.begin(), r.sink.field.rail.end());
  const double x_peak = r.sink.layout.rail_node_x[static_cast<std::size_t>(peak - r.sink.field.rail.begin())];
  const double leading = 2.0 * c.track.sleeper_spacing + c.vehicle.bogie_spacing + c.vehicle.wheelbase;
  double nearest = 1e9;
  for (const double offset :
       {0.0, c.vehicle.wheelbase, c.vehicle.bogie_spacing, c.vehicle.bogie_spacing + c.vehicle.wheelbase}) {
    nearest = std::min(nearest, std::abs(leading - offset - x_peak));
  }
  EXPECT_LE(nearest, c.track.sleeper_spacing);
  EXPECT_GT(*peak, 0.0);
}

TEST(SolverStatic, BandCholmodAndFrontalGiveTheSameField) {
  // All three factorize the same SPD matrix without pivoting in the same (natural) order; the
  // field agrees to round-off. 1e-10 relative to the largest deflection (the design's bound).
  model::Config c;
  c.analysis.type = model::AnalysisType::Static;
  std::vector<TrackField> fields;
  for (const auto type : {model::SolverType::Band, model::SolverType::Cholmod, model::SolverType::Frontal}) {
    c.solver.type = type;
    fields.push_back(run_static(c).sink.field);
  }
  const double scale = *std::max_element(fields[0].rail.begin(), fields[0].rail.end());
  ASSERT_GT(scale, 0.0);
  for (std::size_t s = 1; s < fields.size(); ++s) {
    for (std::size_t i = 0; i < fields[0].rail.size(); ++i) {
      EXPECT_NEAR(fields[s].rail[i], fields[0].rail[i], 1e-10 * scale)
          << "solver " << s << " rail node " << i;
    }
    for (std::size_t i = 0; i < fields[0].sleeper.size(); ++i) {
      EXPECT_NEAR(fields[s].sleeper[i], fields[0].sleeper[i], 1e-10 * scale)
          << "solver " << s << " sleeper " << i;
      EXPECT_NEAR(fields[s].ballast[i], fields[0].ballast[i], 1e-10 * scale)
          << "solver " << s << " ballast " << i;
    }
  }
}

// Hanging sleepers in the static analysis: one 100 kN load over the middle sleeper 50. A gap of 0
// reproduces the intact track (the link is compressed there; the active-set solve on the factor of K
// without the link equals the factor with it to round-off: 1e-9 relative); a gap the load cannot
// close leaves the sleeper's ballast mass unloaded (z_b = 0 to round-off, bound 1e-15 m) and its
// neighbours' ballast masses go down further than intact.
TEST(SolverStatic, HangingSleeperCarriesNothingUntilItsGapCloses) {
  model::Config c;
  c.analysis.type = model::AnalysisType::Static;
  c.track.sleepers = 101;
  c.vehicle.model = model::VehicleModel::MovingForce;
  c.vehicle.wheel_loads = {100e3};
  c.vehicle.wheel_offsets = {0.0};
  c.vehicle.start_position = 50 * c.track.sleeper_spacing;
  c.solver.type = model::SolverType::Band;
  const StaticResult intact = run_static(c);
  model::TrackDefectParams hanging;
  hanging.name = "defect.1";
  hanging.type = model::TrackDefectType::HangingSleeper;
  hanging.sleeper = 50;
  hanging.gap = 0.0;
  c.defects.push_back(hanging);
  const StaticResult closed = run_static(c);
  for (std::size_t i = 0; i < intact.sink.field.rail.size(); ++i) {
    EXPECT_NEAR(closed.sink.field.rail[i], intact.sink.field.rail[i], 1e-9 * intact.sink.field.rail[100]);
  }
  EXPECT_NEAR(closed.summary.maxima.sleeper_ballast_force, intact.summary.maxima.sleeper_ballast_force,
              1e-9 * intact.summary.maxima.sleeper_ballast_force);
  c.defects[0].gap = 5e-3;  // far more than the 0.6 mm the sleeper goes down
  const StaticResult open = run_static(c);
  EXPECT_NEAR(open.sink.field.ballast[50], 0.0, 1e-15);
  EXPECT_EQ(open.summary.maxima.sleeper_ballast_force, 0.0);
  EXPECT_GT(open.sink.field.ballast[49], intact.sink.field.ballast[49]);
  EXPECT_GT(open.sink.field.ballast[51], intact.sink.field.ballast[51]);
  EXPECT_GT(open.summary.maxima.probe[static_cast<int>(Probe::RailSupport)].displacement,
            intact.summary.maxima.probe[static_cast<int>(Probe::RailSupport)].displacement);
}

}  // namespace
}  // namespace dati::solver
