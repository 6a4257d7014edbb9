#pragma once
// What the dynamic run keeps of the track besides the step records: the max / min envelopes of
// every rail, sleeper and ballast DOF, and the point probes of the paper's observables.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <utility>
#include <vector>

#include "model/dof_map.hpp"
#include "solver/results.hpp"

namespace dati::solver {

/// max[k] = std::max(max[k], u[k]) and min[k] = std::min(min[k], u[k]) for k in [0, count).
void fold_envelope(const double* u, double* max, double* min, std::size_t count);

/// Max/min over time of every rail node deflection, sleeper and ballast displacement. The step
/// updates the max and min of every DOF of its range in two contiguous arrays (one loop the compiler
/// vectorizes; rotations included, whose entries are never read), and the fields are read out of
/// them at the end. The windowed step updates the DOFs of its window and folds zero into those that
/// left it (their state is exactly zero from then on). Arrays allocated once.
class EnvelopeTracker {
 public:
  explicit EnvelopeTracker(const model::DofMap& dofs)
      : max_(static_cast<std::size_t>(dofs.size()), -std::numeric_limits<double>::infinity()),
        min_(static_cast<std::size_t>(dofs.size()), std::numeric_limits<double>::infinity()) {
    // Each field's DOFs, looked up once.
    rail_dofs_.reserve(static_cast<std::size_t>(dofs.rail_nodes()));
    for (std::int64_t node = 0; node < dofs.rail_nodes(); ++node)
      rail_dofs_.push_back(dofs.rail_deflection(node));
    sleeper_dofs_.reserve(static_cast<std::size_t>(dofs.sleepers()));
    ballast_dofs_.reserve(static_cast<std::size_t>(dofs.sleepers()));
    for (std::int64_t i = 0; i < dofs.sleepers(); ++i) {
      sleeper_dofs_.push_back(dofs.sleeper(i));
      ballast_dofs_.push_back(dofs.ballast(i));
    }
    for (auto* field : {&envelopes_.max, &envelopes_.min}) {
      field->rail.resize(rail_dofs_.size());
      field->sleeper.resize(sleeper_dofs_.size());
      field->ballast.resize(ballast_dofs_.size());
    }
  }
  /// The DOFs in [first, end) take their values from u.
  void update(const double* u, DofIndex first, DofIndex end) {
    if (end <= first) return;
    fold_envelope(u + first, max_.data() + first, min_.data() + first, static_cast<std::size_t>(end - first));
  }
  /// The DOFs in [first, end) are zero.
  void fold_zero(DofIndex first, DofIndex end) {
    for (DofIndex dof = first; dof < end; ++dof) {
      const auto k = static_cast<std::size_t>(dof);
      max_[k] = std::max(max_[k], 0.0);
      min_[k] = std::min(min_[k], 0.0);
    }
  }
  /// The fields' envelopes so far.
  const Envelopes& envelopes() {
    const auto read = [](const std::vector<DofIndex>& field_dofs, const std::vector<double>& of_dof,
                         std::vector<double>& field) {
      for (std::size_t k = 0; k < field_dofs.size(); ++k)
        field[k] = of_dof[static_cast<std::size_t>(field_dofs[k])];
    };
    for (const auto& [of_dof, field] :
         {std::pair{&max_, &envelopes_.max}, std::pair{&min_, &envelopes_.min}}) {
      read(rail_dofs_, *of_dof, field->rail);
      read(sleeper_dofs_, *of_dof, field->sleeper);
      read(ballast_dofs_, *of_dof, field->ballast);
    }
    return envelopes_;
  }

 private:
  std::vector<double> max_, min_;  ///< per DOF
  std::vector<DofIndex> rail_dofs_, sleeper_dofs_, ballast_dofs_;
  Envelopes envelopes_;
};

inline void update_max(ProbeValue& max, const ProbeValue& value) {
  max.displacement = std::max(max.displacement, std::abs(value.displacement));
  max.velocity = std::max(max.velocity, std::abs(value.velocity));
  max.acceleration = std::max(max.acceleration, std::abs(value.acceleration));
}

/// A point probe of the track: sum_k weights[k] * state[dofs[k]] for d, v, a.
struct PointProbe {
  std::array<DofIndex, 4> dofs{};
  std::array<double, 4> weights{};
  int terms = 0;
  ProbeValue read(std::span<const double> u, std::span<const double> v, std::span<const double> a) const {
    ProbeValue value;
    for (int k = 0; k < terms; ++k) {
      const auto dof = static_cast<std::size_t>(dofs[static_cast<std::size_t>(k)]);
      const double w = weights[static_cast<std::size_t>(k)];
      value.displacement += w * u[dof];
      value.velocity += w * v[dof];
      value.acceleration += w * a[dof];
    }
    return value;
  }
};

inline PointProbe single_dof_probe(DofIndex dof) {
  PointProbe probe;
  probe.dofs[0] = dof;
  probe.weights[0] = 1.0;
  probe.terms = 1;
  return probe;
}

}  // namespace dati::solver
