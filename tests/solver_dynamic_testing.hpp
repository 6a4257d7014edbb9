#pragma once
// Helpers shared by the tests/solver_dynamic_*_test.cpp files: a ResultSink that keeps everything in
// memory, and small track/train configurations that run in a fraction of a second.

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "model/parameters.hpp"
#include "model/track.hpp"
#include "model/train.hpp"
#include "solver/analysis.hpp"
#include "solver/band_solver.hpp"
#include "solver/dynamic_analysis.hpp"
#include "solver/results.hpp"

namespace dati::solver::testing {

/// One recorded step, copied out of the StepRecord's spans.
struct RecordedStep {
  std::int64_t step = 0;
  double time = 0.0;
  std::vector<double> wheel_position, contact_force, rail_deflection_at_wheel, vehicle_displacement,
      vehicle_velocity, vehicle_acceleration;
  ProbeValue probe[kProbeCount];
  double pad_force = 0.0, ballast_force = 0.0;
};

class RecordingSink : public ResultSink {
 public:
  void begin(const RunLayout& layout) override {
    layout_ = layout;
    ++begins;
  }
  void static_field(const TrackField& field) override { static_field_ = field; }
  void step(const StepRecord& r) override {
    RecordedStep s;
    s.step = r.step;
    s.time = r.time;
    s.wheel_position.assign(r.wheel_position.begin(), r.wheel_position.end());
    s.contact_force.assign(r.contact_force.begin(), r.contact_force.end());
    s.rail_deflection_at_wheel.assign(r.rail_deflection_at_wheel.begin(), r.rail_deflection_at_wheel.end());
    s.vehicle_displacement.assign(r.vehicle_displacement.begin(), r.vehicle_displacement.end());
    s.vehicle_velocity.assign(r.vehicle_velocity.begin(), r.vehicle_velocity.end());
    s.vehicle_acceleration.assign(r.vehicle_acceleration.begin(), r.vehicle_acceleration.end());
    for (int k = 0; k < kProbeCount; ++k) s.probe[k] = r.probe[k];
    s.pad_force = r.pad_force;
    s.ballast_force = r.ballast_force;
    steps.push_back(std::move(s));
  }
  void snapshot(std::int64_t step, double time, const TrackField& field) override {
    snapshot_steps.push_back(step);
    snapshot_times.push_back(time);
    snapshots.push_back(field);
  }
  void envelopes(const Envelopes& e) override { envelopes_ = e; }
  void end(const RunSummary& summary) override {
    summary_ = summary;
    ++ends;
  }

  std::vector<std::int64_t> snapshot_steps;
  std::vector<double> snapshot_times;
  std::vector<TrackField> snapshots;
  RunLayout layout_;
  TrackField static_field_;
  std::vector<RecordedStep> steps;
  Envelopes envelopes_;
  RunSummary summary_;
  int begins = 0, ends = 0;
};

/// The dynamic run of `config` with the band solver, everything recorded.
inline RecordingSink record_run(const model::Config& config) {
  const model::Track track(config);
  BandSolver band;
  RecordingSink sink;
  run_dynamic_analysis(config, track, band, sink);
  return sink;
}

/// A sink that only counts (for timing runs).
class NullSink : public ResultSink {
 public:
  void begin(const RunLayout&) override {}
  void static_field(const TrackField&) override {}
  void step(const StepRecord&) override { ++count; }
  void envelopes(const Envelopes&) override {}
  void end(const RunSummary&) override {}
  std::int64_t count = 0;
};

/// A short track and a compact half car (bogie spacing 3 m, wheelbase 1.5 m: 4.5 m over the
/// axles) so that a whole car passes a 40-sleeper track in a few thousand steps. Everything else
/// at the docs/input.md defaults.
inline model::Config compact_config(std::int64_t sleepers = 40) {
  model::Config config;
  config.track.sleepers = sleepers;
  config.vehicle.bogie_spacing = 3.0;
  config.vehicle.wheelbase = 1.5;
  config.vehicle.length = 6.0;
  return config;
}

/// Adds a v-shaped rail dip (model/irregularity.hpp) starting `ahead` m in front of the leading
/// wheel's start position: a deep one makes the wheels lose contact.
inline void add_v_shape_ahead(model::Config& config, double ahead, double length, double depth) {
  const std::vector<model::Wheel> wheels = model::train_wheels(config.vehicle);
  model::IrregularityParams dip;
  dip.name = "irregularity." + std::to_string(config.irregularities.size() + 1);
  dip.type = "v-shape";
  dip.start = model::train_motion(config, wheels).leading_start + ahead;
  dip.length = length;
  dip.depth = depth;
  config.irregularities.push_back(dip);
}

/// Adds a hanging sleeper (model/track_defects.hpp): `sleeper` rests on its ballast only once the
/// gap (m) has closed.
inline void add_hanging_sleeper(model::Config& config, std::int64_t sleeper, double gap) {
  model::TrackDefectParams hanging;
  hanging.name = "defect." + std::to_string(config.defects.size() + 1);
  hanging.type = model::TrackDefectType::HangingSleeper;
  hanging.sleeper = sleeper;
  hanging.gap = gap;
  config.defects.push_back(hanging);
}

/// The track's k K + c C + m M assembled densely from its element stream (reference solutions).
inline Eigen::MatrixXd dense_track_matrix(const model::Track& track, double k, double c, double m) {
  const auto n = static_cast<Eigen::Index>(track.dofs().size());
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
  track.for_each_element([&](const model::ElementView& view) {
    const model::ElementMatrices& e = *view.matrices;
    for (int i = 0; i < view.size; ++i) {
      for (int j = 0; j < view.size; ++j) {
        a(view.dofs[static_cast<std::size_t>(i)], view.dofs[static_cast<std::size_t>(j)]) +=
            k * e.K(i, j) + c * e.C(i, j) + m * e.M(i, j);
      }
    }
  });
  return a;
}

/// Largest |a_i - b_i| over two equally long vectors.
inline double max_difference(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0.0;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) d = std::max(d, std::abs(a[i] - b[i]));
  return a.size() == b.size() ? d : INFINITY;
}

}  // namespace dati::solver::testing
