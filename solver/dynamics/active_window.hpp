#pragma once
// The active window of the windowed step (docs/dynamics.md section 10).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <span>

#include "solver/linear_solver.hpp"

namespace dati::solver {

/// A range of DOFs [first, end).
struct DofRange {
  DofIndex first = 0, end = 0;
  DofIndex size() const { return end - first; }
};

/// The largest |u[r]|, |v[r]|, |a[r]| for r < rows, in one loop over the three arrays (a maximum,
/// whatever the order: vectorized on the magnitudes' bits, which order as the magnitudes do).
std::array<double, 3> largest_magnitudes(const double* u, const double* v, const double* a, std::size_t rows);

/// The windowed step's bookkeeping (docs/dynamics.md section 10): the run's maxima of |u|, |v|, |a|
/// over every DOF and step so far, the rows of the last state above tolerance x those maxima (the
/// active rows), the loads of this step, and from them the window W = active rows and loads widened
/// by bandwidth + margin on each side.
class ActiveWindow {
 public:
  ActiveWindow(DofIndex dofs, DofIndex bandwidth, DofIndex margin, double tolerance)
      : n_(dofs), widen_(bandwidth + margin), tolerance_(tolerance) {}
  /// Scans rows [first, end) of the state (zero outside): raises the maxima to include it, then
  /// sets the active rows to those of the range above tolerance x the maxima.
  void scan(std::span<const double> u, std::span<const double> v, std::span<const double> a, DofIndex first,
            DofIndex end) {
    double mu = max_u_, mv = max_v_, ma = max_a_;
    if (end > first) {
      const auto i = static_cast<std::size_t>(first);
      const std::array<double, 3> largest =
          largest_magnitudes(u.data() + i, v.data() + i, a.data() + i, static_cast<std::size_t>(end - first));
      mu = std::max(mu, largest[0]);
      mv = std::max(mv, largest[1]);
      ma = std::max(ma, largest[2]);
    }
    max_u_ = mu;
    max_v_ = mv;
    max_a_ = ma;
    const double tu = tolerance_ * mu, tv = tolerance_ * mv, ta = tolerance_ * ma;
    const auto above = [&](DofIndex r) {
      const auto i = static_cast<std::size_t>(r);
      return std::abs(u[i]) > tu || std::abs(v[i]) > tv || std::abs(a[i]) > ta;
    };
    DofIndex low = first, high = end - 1;
    while (low < end && !above(low)) ++low;
    while (high >= low && !above(high)) --high;
    active_first_ = low < end ? low : n_;
    active_last_ = low < end ? high : -1;
  }
  /// A load acts on `dof` this step.
  void include(DofIndex dof) {
    active_first_ = std::min(active_first_, dof);
    active_last_ = std::max(active_last_, dof);
  }
  /// This step's window from the active rows and the loads included since the last scan.
  DofRange window() const {
    if (active_last_ < active_first_) return {};
    return {std::max<DofIndex>(0, active_first_ - widen_), std::min(n_, active_last_ + 1 + widen_)};
  }
  /// Rows [first, end) are about to be set to zero: the largest of them relative to the maxima
  /// (max of |u|/max|u|, |v|/max|v|, |a|/max|a|; <= tolerance, they were scanned below it), also
  /// kept as largest_dropped().
  double drop(std::span<const double> u, std::span<const double> v, std::span<const double> a, DofIndex first,
              DofIndex end) {
    double largest = 0.0;
    const auto relative = [](double value, double max) { return max > 0.0 ? std::abs(value) / max : 0.0; };
    for (DofIndex r = first; r < end; ++r) {
      const auto i = static_cast<std::size_t>(r);
      largest = std::max({largest, relative(u[i], max_u_), relative(v[i], max_v_), relative(a[i], max_a_)});
    }
    largest_dropped_ = std::max(largest_dropped_, largest);
    return largest;
  }
  double largest_dropped() const { return largest_dropped_; }

 private:
  DofIndex n_, widen_;
  double tolerance_;
  double max_u_ = 0.0, max_v_ = 0.0, max_a_ = 0.0;
  DofIndex active_first_ = 0, active_last_ = -1;
  double largest_dropped_ = 0.0;
};

}  // namespace dati::solver
