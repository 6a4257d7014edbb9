#pragma once
// What the dynamic run keeps of the track besides the step records: the max / min envelopes of
// every rail, sleeper and ballast DOF, and the point probes of the paper's observables.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "model/dof_map.hpp"
#include "solver/results.hpp"

namespace dati::solver {

/// max[k] = std::max(max[k], u[dofs[k]]) and min[k] = std::min(min[k], u[dofs[k]]) for k in
/// [0, count) (one loop the compiler vectorizes, AVX2 where the CPU has it).
void fold_field(const double* u, const std::int32_t* dofs, double* max, double* min, std::size_t count);
/// The same with every value zero.
void fold_zero_field(double* max, double* min, std::size_t count);

/// Max/min over time of every rail node deflection, sleeper and ballast displacement, updated in
/// place (indices and rows allocated once). The windowed step updates the DOFs of its window and
/// folds zero into those that left it (their state is exactly zero from then on).
class EnvelopeTracker {
 public:
  explicit EnvelopeTracker(const model::DofMap& dofs) {
    const double inf = std::numeric_limits<double>::infinity();
    for (auto* field : {&envelopes_.max, &envelopes_.min}) {
      const double start = field == &envelopes_.max ? -inf : inf;
      field->rail.assign(static_cast<std::size_t>(dofs.rail_nodes()), start);
      field->sleeper.assign(static_cast<std::size_t>(dofs.sleepers()), start);
      field->ballast.assign(static_cast<std::size_t>(dofs.sleepers()), start);
    }
    // Each field's DOFs, looked up once (every step reads those of its window).
    rail_dofs_.reserve(static_cast<std::size_t>(dofs.rail_nodes()));
    for (std::int64_t node = 0; node < dofs.rail_nodes(); ++node)
      rail_dofs_.push_back(static_cast<std::int32_t>(dofs.rail_deflection(node)));
    sleeper_dofs_.reserve(static_cast<std::size_t>(dofs.sleepers()));
    ballast_dofs_.reserve(static_cast<std::size_t>(dofs.sleepers()));
    for (std::int64_t i = 0; i < dofs.sleepers(); ++i) {
      sleeper_dofs_.push_back(static_cast<std::int32_t>(dofs.sleeper(i)));
      ballast_dofs_.push_back(static_cast<std::int32_t>(dofs.ballast(i)));
    }
  }
  /// The DOFs in [first, end) take their values from u.
  void update(const double* u, DofIndex first, DofIndex end) { visit(u, first, end); }
  /// The DOFs in [first, end) are zero.
  void fold_zero(DofIndex first, DofIndex end) { visit(nullptr, first, end); }
  const Envelopes& envelopes() const { return envelopes_; }

 private:
  /// Each field's entries whose DOF (ascending in the entry: DofMap numbers along the track) lies
  /// in [first, end) take u's value, or zero for u == nullptr.
  void visit(const double* u, DofIndex first, DofIndex end) {
    if (end <= first) return;
    const auto field = [&](const std::vector<std::int32_t>& field_dofs, std::vector<double>& max,
                           std::vector<double>& min) {
      const auto entry_at = [&](DofIndex dof) {  // first entry whose DOF is >= dof
        return static_cast<std::size_t>(
            std::lower_bound(field_dofs.begin(), field_dofs.end(), dof,
                             [](std::int32_t entry, DofIndex value) { return entry < value; }) -
            field_dofs.begin());
      };
      const std::size_t begin = entry_at(first), count = entry_at(end) - begin;
      if (u != nullptr) {
        fold_field(u, field_dofs.data() + begin, max.data() + begin, min.data() + begin, count);
      } else {
        fold_zero_field(max.data() + begin, min.data() + begin, count);
      }
    };
    field(rail_dofs_, envelopes_.max.rail, envelopes_.min.rail);
    field(sleeper_dofs_, envelopes_.max.sleeper, envelopes_.min.sleeper);
    field(ballast_dofs_, envelopes_.max.ballast, envelopes_.min.ballast);
  }
  std::vector<std::int32_t> rail_dofs_, sleeper_dofs_, ballast_dofs_;  ///< ascending (DofMap's order)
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
