#pragma once
// A wheel's load on the track in the windowed step, and the mean rail deflection over a patch.

#include <algorithm>
#include <array>
#include <cstdint>
#include <span>

#include "model/track.hpp"
#include "solver/dynamic_system.hpp"

namespace dati::solver {

/// A wheel's load column in the windowed step: per rail node it touches, the coefficients of the
/// four cached unit responses (UnitResponseCache: e_w, e_theta, M e_w, C e_w) and their window.
struct WheelLoad {
  static constexpr int kMaxNodes = 6;
  int nodes = 0;
  std::array<std::int64_t, kMaxNodes> node{};
  std::array<std::array<double, 4>, kMaxNodes> coefficient{};
  std::array<UnitResponseCache::Window, kMaxNodes> window{};
  DofIndex span_first = 0, span_end = 0;  ///< the union of the windows' rows (set_span)
  /// span_first, span_end := the smallest and the largest row of the windows.
  void set_span() {
    span_first = 0;
    span_end = 0;
    for (int k = 0; k < nodes; ++k) {
      const UnitResponseCache::Window& w = window[static_cast<std::size_t>(k)];
      span_first = k == 0 ? w.first : std::min(span_first, w.first);
      span_end = k == 0 ? w.first + w.size : std::max(span_end, w.first + w.size);
    }
  }
  std::array<double, 4>& at(std::int64_t n) {
    for (int k = 0; k < nodes; ++k) {
      if (node[static_cast<std::size_t>(k)] == n) return coefficient[static_cast<std::size_t>(k)];
    }
    node[static_cast<std::size_t>(nodes)] = n;
    coefficient[static_cast<std::size_t>(nodes)] = {0.0, 0.0, 0.0, 0.0};
    return coefficient[static_cast<std::size_t>(nodes++)];
  }
  /// Its response at DOF d (m/N).
  double response(DofIndex d) const {
    double value = 0.0;
    for (int k = 0; k < nodes; ++k) {
      const UnitResponseCache::Window& w = window[static_cast<std::size_t>(k)];
      const DofIndex r = d - w.first;
      if (r < 0 || r >= w.size) continue;
      const std::array<double, 4>& c = coefficient[static_cast<std::size_t>(k)];
      value += c[0] * w.column(0)[r] + c[1] * w.column(1)[r] + c[2] * w.column(2)[r] + c[3] * w.column(3)[r];
    }
    return value;
  }
};

/// sum_t weights[t] value(dofs[t]) over a patch's terms, summed in t order (w = 0, then each term).
template <class Value>
double patch_sum(const model::RailPatch& patch, const Value& value) {
  double w = 0.0;
  for (int t = 0; t < patch.terms; ++t)
    w += patch.weights[static_cast<std::size_t>(t)] * value(patch.dofs[static_cast<std::size_t>(t)]);
  return w;
}

/// Mean rail deflection over a patch: sum_k weights[k] u[dofs[k]] (the interior term is the caller's).
inline double patch_mean(const model::RailPatch& patch, std::span<const double> u) {
  return patch_sum(patch, [&](DofIndex d) { return u[static_cast<std::size_t>(d)]; });
}

}  // namespace dati::solver
