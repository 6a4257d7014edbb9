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

/// Max/min over time of every rail node deflection, sleeper and ballast displacement, updated in
/// place (indices and rows allocated once). The windowed step updates the DOFs of its window and
/// folds zero into those that left it (their state is exactly zero from then on).
class EnvelopeTracker {
 public:
  explicit EnvelopeTracker(const model::DofMap& dofs) : dofs_(dofs) {
    const double inf = std::numeric_limits<double>::infinity();
    for (auto* field : {&envelopes_.max, &envelopes_.min}) {
      const double start = field == &envelopes_.max ? -inf : inf;
      field->rail.assign(static_cast<std::size_t>(dofs.rail_nodes()), start);
      field->sleeper.assign(static_cast<std::size_t>(dofs.sleepers()), start);
      field->ballast.assign(static_cast<std::size_t>(dofs.sleepers()), start);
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
    const auto field = [&](std::int64_t count, auto dof_of, std::vector<double>& max,
                           std::vector<double>& min) {
      const auto entry_at = [&](DofIndex dof) {  // first entry whose DOF is >= dof
        std::int64_t low = 0, high = count;
        while (low < high) {
          const std::int64_t mid = low + (high - low) / 2;
          if (dof_of(mid) < dof) {
            low = mid + 1;
          } else {
            high = mid;
          }
        }
        return low;
      };
      for (std::int64_t k = entry_at(first), stop = entry_at(end); k < stop; ++k) {
        const double value = u != nullptr ? u[dof_of(k)] : 0.0;
        const auto i = static_cast<std::size_t>(k);
        max[i] = std::max(max[i], value);
        min[i] = std::min(min[i], value);
      }
    };
    field(
        dofs_.rail_nodes(), [&](std::int64_t k) { return dofs_.rail_deflection(k); }, envelopes_.max.rail,
        envelopes_.min.rail);
    field(
        dofs_.sleepers(), [&](std::int64_t k) { return dofs_.sleeper(k); }, envelopes_.max.sleeper,
        envelopes_.min.sleeper);
    field(
        dofs_.sleepers(), [&](std::int64_t k) { return dofs_.ballast(k); }, envelopes_.max.ballast,
        envelopes_.min.ballast);
  }
  const model::DofMap& dofs_;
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
