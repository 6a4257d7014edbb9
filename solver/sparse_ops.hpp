#pragma once
// Compact symmetric sparse matrices assembled once from the track's element stream, for the
// products a time step needs (M and C times the Newmark predictors; K and C for the
// generalized-alpha out-of-balance term) without touching the factor.
//
// Storage: the upper triangle (diagonal first in each row, then columns ascending), `count`
// matrices interleaved on one shared pattern, so one pass over the indices serves them all:
// y = sum_m A_m x_m. A track is periodic, so its rows repeat: each distinct row (its column
// offsets j - i and values) is stored once as a *row pattern*, and each row holds only the number
// of its pattern -- 4 bytes per DOF, whatever the track length (a uniform track has a few dozen
// patterns; every defect adds a few). Assembly streams the elements once to find each DOF's last
// element (4 bytes per DOF, freed) and once to accumulate the rows, closing each row at its DOF's
// last element; the values are summed in stream order, as a CSR assembly would. Products allocate
// nothing.
//
// A support that varies along the line ([zone.N], [field.N], supports_file) would make every
// support's rows distinct. It is carried instead as a SupportCorrection: the rows are assembled from
// the base elements (model::Track::for_each_base_element: the uniform values times the track
// defects' factors, so the rows repeat as for the uniform track) and every product adds, sleeper by
// sleeper, the difference local - base, which is linear in the support's values: a few links and
// diagonals on the sleeper's DOFs weighted by (value - uniform value) x the defect's factor, read
// from the SupportProfile's columns (nothing per sleeper is stored here). A uniform track has no
// correction and takes no step of it. Beam sleepers (sleeper.model = beam) with a varying
// ballast.stiffness or ballast.damping, whose foundation is spread over the sleeper beam elements,
// keep the direct assembly: every varied row a pattern of its own. A varying sleeper spacing is the
// rail's: its bays' rail elements are in the base stream as they are, and bays of one spacing share
// their rows (each bay's length is its spacing exactly); only a ramp's bays add patterns.

#include <algorithm>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "model/conventions.hpp"
#include "model/track.hpp"

namespace dati::solver {

/// How one matrix is combined from the element matrices: A = k K + c C + m M.
struct MatrixCoefficients {
  double stiffness = 0.0;
  double damping = 0.0;
  double mass = 0.0;
};

/// A varying support as a correction to operators assembled from the base elements (see the file
/// comment): matrix m's correction at support i is
///   sum over varied keys k of delta_k,i * weight_k,m * P_k,
/// weight_k,m = the MatrixCoefficients' factor of k's matrix (K, C or M), delta_k,i = (value_k,i -
/// uniform_k) x the defect factor of k at i, and P_k a fixed pattern on i's DOFs: the pad's link
/// (w_rail over i, z_s), the ballast's link (z_s, z_b; none at a hanging sleeper, whose link is not
/// in the elements), each link [[1, -1], [-1, 1]]; the sleeper mass's diagonal z_s; the ballast
/// mass's and the formation's diagonal z_b; the shear link (z_b,i-1, z_b,i), whose delta is the
/// mean of the two sleepers' values minus the uniform one. Keys whose weight is 0 in every matrix
/// are left out (a stiffness key costs Newmark's M, C nothing). Holds pointers into the track's
/// SupportProfile: valid while the track lives.
class SupportCorrection {
 public:
  static constexpr int kMaxMatrices = 3;

  SupportCorrection() = default;
  /// True when from_track carries `track`'s varying support as a correction: some support key
  /// (not the sleeper spacing) varies, and no beam sleeper has a varying ballast stiffness or
  /// damping.
  static bool carries(const model::Track& track);
  /// The correction of `track` (carries(track)) for `matrices` (at most kMaxMatrices; throws
  /// std::invalid_argument for more).
  SupportCorrection(const model::Track& track, std::span<const MatrixCoefficients> matrices);

  /// No term: nothing to add.
  bool empty() const { return terms_.empty(); }
  /// Largest column - row offset of an entry the correction adds (0 when empty).
  DofIndex bandwidth() const { return bandwidth_; }
  /// The sleepers [first, end) whose correction may touch a DOF of [first_dof, end_dof).
  std::pair<std::int64_t, std::int64_t> sleepers_touching(DofIndex first_dof, DofIndex end_dof) const {
    const std::int64_t first = std::max<std::int64_t>(0, first_dof / stride_ - 1);
    const std::int64_t end = std::min<std::int64_t>(sleepers_, end_dof / stride_ + 2);
    return {first, std::max(first, end)};
  }
  /// The sleepers [first, end) within sleepers_touching(first_dof, end_dof) whose correction
  /// touches DOFs of [first_dof, end_dof) only (their products need no range checks).
  std::pair<std::int64_t, std::int64_t> sleepers_inside(DofIndex first_dof, DofIndex end_dof) const {
    const auto [touch_first, touch_end] = sleepers_touching(first_dof, end_dof);
    // Sleeper i's DOFs lie in [(i - 1) stride + ballast, i stride + ballast] (rail = 0).
    std::int64_t first = (first_dof + stride_ - 1) / stride_ + 1;
    std::int64_t end = end_dof - 1 - ballast_ >= 0 ? (end_dof - 1 - ballast_) / stride_ + 1 : 0;
    first = std::clamp(first, touch_first, touch_end);
    end = std::clamp(end, first, touch_end);
    return {first, end};
  }
  /// Bytes held (the terms and the defects' factors; nothing per sleeper).
  std::uint64_t bytes() const;

  /// For every sleeper i in [first, end), each varied key whose delta is not zero there:
  /// link(p, q, c) for a link (c: the matrices' count values, added to (p, p) and (q, q) and
  /// subtracted from (p, q) and (q, p); p < q) or diagonal(p, c) for a diagonal (c added to (p, p)).
  /// A link or diagonal may come once per key: the visits add.
  template <typename Link, typename Diagonal>
  void for_each(std::int64_t first, std::int64_t end, Link&& link, Diagonal&& diagonal) const;
  /// For sleepers [first, end): add(p, sum_m (D_m x_m)_p) for the DOFs p the correction D touches,
  /// x(m, p) the vectors' entries (e.g. zero outside a window).
  template <typename X, typename Add>
  void apply(std::int64_t first, std::int64_t end, X&& x, Add&& add) const;

 private:
  template <int kCount, typename Link, typename Diagonal>
  void for_each_fixed(std::int64_t first, std::int64_t end, Link& link, Diagonal& diagonal) const;
  template <int kCount, bool kDefects, typename Link, typename Diagonal>
  void for_each_sleeper(std::int64_t first, std::int64_t end, Link& link, Diagonal& diagonal) const;
  template <int kCount, typename X, typename Add>
  void apply_fixed(std::int64_t first, std::int64_t end, X& x, Add& add) const;

  enum Place : int { kPad, kBallast, kShear, kSleeperDiagonal, kBallastDiagonal, kPlaces };
  enum Factor : int {
    kNoFactor = -1,
    kPadStiffness,
    kPadDamping,
    kBallastStiffness,
    kBallastDamping,
    kFormationStiffness,
    kFormationDamping,
    kFactors
  };
  struct Term {
    const double* values = nullptr;  ///< the profile's column, one per sleeper
    double uniform = 0.0;
    int place = kPad;
    int factor = kNoFactor;
    double weight[kMaxMatrices] = {0.0, 0.0, 0.0};
  };
  /// A support with track defects: its factors (model::SupportModification).
  struct Defect {
    std::int64_t sleeper = 0;
    double factor[kFactors] = {1.0, 1.0, 1.0, 1.0, 1.0, 1.0};
    bool hanging = false;
  };

  int count_ = 0;
  std::int64_t sleepers_ = 0;
  DofIndex stride_ = 1, rail_ = 0, sleeper_ = 0, ballast_ = 0;  ///< sleeper i's DOFs: i stride + these
  DofIndex bandwidth_ = 0;
  bool place_[kPlaces] = {false, false, false, false, false};
  std::vector<Term> terms_;
  std::vector<Defect> defects_;  ///< sorted by sleeper
};

template <typename Link, typename Diagonal>
void SupportCorrection::for_each(std::int64_t first, std::int64_t end, Link&& link,
                                 Diagonal&& diagonal) const {
  switch (count_) {
    case 1:
      for_each_fixed<1>(first, end, link, diagonal);
      return;
    case 2:
      for_each_fixed<2>(first, end, link, diagonal);
      return;
    default:
      for_each_fixed<3>(first, end, link, diagonal);
      return;
  }
}

template <int kCount, typename Link, typename Diagonal>
void SupportCorrection::for_each_fixed(std::int64_t first, std::int64_t end, Link& link,
                                       Diagonal& diagonal) const {
  if (defects_.empty()) {
    for_each_sleeper<kCount, false>(first, end, link, diagonal);
  } else {
    for_each_sleeper<kCount, true>(first, end, link, diagonal);
  }
}

template <int kCount, bool kDefects, typename Link, typename Diagonal>
void SupportCorrection::for_each_sleeper(std::int64_t first, std::int64_t end, Link& link,
                                         Diagonal& diagonal) const {
  if (terms_.empty()) return;
  first = std::max<std::int64_t>(first, 0);
  end = std::min(end, sleepers_);
  auto defect = std::lower_bound(defects_.begin(), defects_.end(), first,
                                 [](const Defect& d, std::int64_t i) { return d.sleeper < i; });
  for (std::int64_t i = first; i < end; ++i) {
    const Defect* here = nullptr;
    if constexpr (kDefects) {
      while (defect != defects_.end() && defect->sleeper < i) ++defect;
      if (defect != defects_.end() && defect->sleeper == i) here = &*defect;
    }
    const auto at = static_cast<std::size_t>(i);
    const DofIndex base = i * stride_;
    const DofIndex r = base + rail_, s = base + sleeper_, b = base + ballast_;
    // Key by key (each key's pattern visited on its own; the visits add).
    for (const Term& t : terms_) {
      double delta = 0.0;
      if (t.place == kShear) {
        if (i == 0) continue;
        delta = 0.5 * (t.values[at - 1] + t.values[at]) - t.uniform;
      } else {
        delta = t.values[at] - t.uniform;
      }
      if constexpr (kDefects) {
        if (here != nullptr) {
          if (t.place == kBallast && here->hanging) continue;
          if (t.factor != kNoFactor) delta *= here->factor[t.factor];
        }
      }
      if (delta == 0.0) continue;
      double c[kCount];
      for (int m = 0; m < kCount; ++m) c[m] = t.weight[m] * delta;
      const double* coefficients = c;
      switch (t.place) {
        case kPad:
          link(r, s, coefficients);
          break;
        case kBallast:
          link(s, b, coefficients);
          break;
        case kShear:
          link(b - stride_, b, coefficients);
          break;
        case kSleeperDiagonal:
          diagonal(s, coefficients);
          break;
        default:
          diagonal(b, coefficients);
          break;
      }
    }
  }
}

template <typename X, typename Add>
void SupportCorrection::apply(std::int64_t first, std::int64_t end, X&& x, Add&& add) const {
  switch (count_) {
    case 1:
      apply_fixed<1>(first, end, x, add);
      return;
    case 2:
      apply_fixed<2>(first, end, x, add);
      return;
    default:
      apply_fixed<3>(first, end, x, add);
      return;
  }
}

template <int kCount, typename X, typename Add>
void SupportCorrection::apply_fixed(std::int64_t first, std::int64_t end, X& x, Add& add) const {
  // A matrix whose coefficient is 0 here (e.g. M for a damping key) is not formed.
  const auto link = [&](DofIndex p, DofIndex q, const double* c) {
    double d = 0.0;
    for (int m = 0; m < kCount; ++m) {
      if (c[m] != 0.0) d += c[m] * (x(m, p) - x(m, q));
    }
    add(p, d);
    add(q, -d);
  };
  const auto diagonal = [&](DofIndex p, const double* c) {
    double d = 0.0;
    for (int m = 0; m < kCount; ++m) {
      if (c[m] != 0.0) d += c[m] * x(m, p);
    }
    add(p, d);
  };
  for_each_fixed<kCount>(first, end, link, diagonal);
}

class SymmetricSparse {
 public:
  SymmetricSparse() = default;

  /// Assembles the track's element stream once per requested matrix (e.g. {M, C} = {{0,0,1},
  /// {0,1,0}}). Entries that are zero in every matrix are dropped. Throws std::length_error when the
  /// track has more DOFs than 32-bit column indices can address. A varying support that
  /// SupportCorrection::carries is assembled from the base elements plus correction(); otherwise
  /// from_elements.
  static SymmetricSparse from_track(const model::Track& track, std::span<const MatrixCoefficients> matrices);
  /// The direct assembly: every element as Track::for_each_element gives it, no correction (each
  /// support with values of its own adds row patterns of its own).
  static SymmetricSparse from_elements(const model::Track& track,
                                       std::span<const MatrixCoefficients> matrices);

  DofIndex size() const { return n_; }
  int matrices() const { return count_; }
  /// Upper-triangle entries of the whole matrix (diagonal included), per matrix.
  std::int64_t nonzeros() const { return nonzeros_; }
  /// Distinct rows stored.
  std::int64_t patterns() const { return static_cast<std::int64_t>(pattern_start_.size()) - 1; }
  /// Largest column - row offset of an entry, the correction's included (the half bandwidth).
  DofIndex bandwidth() const { return bandwidth_; }
  /// The varying support's correction (empty for a uniform track or the direct assembly); the
  /// matrices are the raw arrays' plus this.
  const SupportCorrection& correction() const { return correction_; }
  /// The raw arrays, for fused kernels: row i's entries are pattern entries
  /// pattern_start()[p] .. pattern_start()[p + 1] - 1 with p = row_pattern()[i], the diagonal
  /// first; entry e's column is i + offsets()[e] and matrix m's value values()[e * matrices() + m].
  /// A kernel on them must add correction() too.
  const std::uint32_t* row_pattern() const { return row_pattern_.data(); }
  const std::uint32_t* pattern_start() const { return pattern_start_.data(); }
  const std::int32_t* offsets() const { return offsets_.data(); }
  const double* values() const { return values_.data(); }
  /// visit(row, values) for every stored entry of column `column` of the symmetric matrices, i.e.
  /// (column, j >= column) from its row and (i < column, column) from the rows above, in this
  /// order (rows ascending after the diagonal's row); values points to the matrices() values. Then
  /// the correction's entries of the column: a row may come again, its values add. O(bandwidth)
  /// rows, no allocation.
  template <typename Visit>
  void for_each_in_column(DofIndex column, Visit&& visit) const {
    const auto d = static_cast<std::size_t>(column);
    const std::uint32_t own = row_pattern_[d];
    for (std::uint32_t e = pattern_start_[own]; e < pattern_start_[own + 1]; ++e)
      visit(column + offsets_[e],
            values_.data() + static_cast<std::size_t>(e) * static_cast<std::size_t>(count_));
    const auto bandwidth = static_cast<std::size_t>(bandwidth_);
    for (std::size_t i = d > bandwidth ? d - bandwidth : 0; i < d; ++i) {
      // A row's offsets ascend: its entry in this column, if any, is the first not below d - i.
      const std::uint32_t p = row_pattern_[i];
      const auto target = static_cast<std::int32_t>(d - i);
      for (std::uint32_t e = pattern_start_[p] + 1; e < pattern_start_[p + 1]; ++e) {
        if (offsets_[e] < target) continue;
        if (offsets_[e] == target)
          visit(static_cast<DofIndex>(i),
                values_.data() + static_cast<std::size_t>(e) * static_cast<std::size_t>(count_));
        break;
      }
    }
    if (correction_.empty()) return;
    const auto [first, end] = correction_.sleepers_touching(column, column + 1);
    correction_.for_each(
        first, end,
        [&](DofIndex p, DofIndex q, const double* c) {
          if (p != column && q != column) return;
          double same[SupportCorrection::kMaxMatrices] = {}, opposite[SupportCorrection::kMaxMatrices] = {};
          for (int m = 0; m < count_; ++m) {
            same[m] = c[m];
            opposite[m] = -c[m];
          }
          visit(column, static_cast<const double*>(same));
          visit(p == column ? q : p, static_cast<const double*>(opposite));
        },
        [&](DofIndex p, const double* c) {
          if (p != column) return;
          double same[SupportCorrection::kMaxMatrices] = {};
          for (int m = 0; m < count_; ++m) same[m] = c[m];
          visit(column, static_cast<const double*>(same));
        });
  }
  /// Bytes of the arrays (per-row pattern numbers, patterns) and of the correction, for reports.
  std::uint64_t bytes() const;

  /// y[i * y_stride] = sum_m (A_m x[m])_i for every row i (overwrites y's strided entries).
  /// x holds matrices() pointers to vectors of size(); y must not alias any x.
  void multiply(const double* const* x, double* y, std::size_t y_stride = 1) const;
  /// The same product with each x[m] a combination of the same `vectors` formed on the fly,
  /// x[m] = sum_k coefficients[m * vectors + k] * vector[k] -- e.g. the Newmark predictors
  /// a0 u + a2 v + a3 a (for M) and a1 u + a4 v + a5 a (for C) -- so no predictor array is written
  /// or read. Before accumulating, the first `zero_width` entries of each output row
  /// y[i * y_stride ...] are set to zero (e.g. a whole row-major right-hand side), so one pass
  /// over the output serves both. Implemented for matrices() = 2 and vectors = 3 (the time step);
  /// throws std::invalid_argument otherwise.
  void multiply_combination(const double* const* vector, int vectors, const double* coefficients, double* y,
                            std::size_t y_stride, std::size_t zero_width) const;
  /// x^T A_m x (e.g. twice the strain or kinetic energy).
  double quadratic_form(int m, const double* x) const;
  /// Entry (i, j) of matrix m (either triangle; zero outside the pattern). For tests; O(row length).
  double entry(int m, DofIndex i, DofIndex j) const;

 private:
  /// The row-pattern assembly of the base (Track::for_each_base_element) or the whole element stream.
  /// multiply() without the correction.
  void multiply_base(const double* const* x, double* y, std::size_t y_stride) const;
  static SymmetricSparse assemble(const model::Track& track, std::span<const MatrixCoefficients> matrices,
                                  bool base);

  DofIndex n_ = 0;
  int count_ = 0;
  DofIndex bandwidth_ = 0;
  std::int64_t nonzeros_ = 0;
  std::vector<std::uint32_t> row_pattern_;    ///< size n
  std::vector<std::uint32_t> pattern_start_;  ///< size patterns + 1
  std::vector<std::int32_t> offsets_;         ///< column - row of each pattern entry; diagonal (0) first
  std::vector<double> values_;                ///< pattern entry e of matrix m at values_[e * count_ + m]
  SupportCorrection correction_;
};

/// A SymmetricSparse by whole rows: row i's entries (i, j) of both triangles, in ascending j (the
/// lower triangle's from the rows above, then the row's own), with the matrices' values. For kernels
/// that gather a row's product instead of scattering the upper triangle; row patterns repeat along a
/// track as the upper ones do, so each distinct row is stored once. Holds no correction
/// (SymmetricSparse::correction() stays the caller's).
class FullRows {
 public:
  FullRows() = default;
  explicit FullRows(const SymmetricSparse& matrix);
  /// Row i's entries are pattern_start()[p] .. pattern_start()[p + 1] - 1 with p = row_pattern()[i];
  /// entry e's column is i + offsets()[e] and matrix m's value values()[e * matrices + m].
  const std::uint32_t* row_pattern() const { return row_pattern_.data(); }
  const std::uint32_t* pattern_start() const { return pattern_start_.data(); }
  const std::int32_t* offsets() const { return offsets_.data(); }
  const double* values() const { return values_.data(); }
  /// Pattern p's diagonal entry (offset 0): the entries before it are the lower triangle's.
  const std::uint32_t* diagonal() const { return diagonal_.data(); }
  std::int64_t patterns() const { return static_cast<std::int64_t>(pattern_start_.size()) - 1; }
  std::uint64_t bytes() const;

  /// Whole bays of rows that repeat: rows first .. first + bays * period() - 1, where row
  /// first + t + b * period() has the pattern of row first + t for every bay b. A kernel can then do
  /// one row type's rows of all those bays together (lanes), each with the same operations in the
  /// same order as row by row.
  struct BayRun {
    std::size_t first = 0;
    std::size_t bays = 0;
  };
  /// The rows of one bay of the track (the shortest shift under which most row patterns repeat);
  /// 0 when the rows do not repeat (then bay_runs() is empty).
  std::size_t period() const { return period_; }
  /// Ascending, disjoint, each at least two bays long.
  const std::vector<BayRun>& bay_runs() const { return bay_runs_; }

  /// The longest period looked for: more rows than any bay of a track model has.
  static constexpr std::size_t kLongestPeriod = 64;

 private:
  void find_bay_runs();

  std::vector<std::uint32_t> row_pattern_;
  std::vector<std::uint32_t> pattern_start_;
  std::vector<std::uint32_t> diagonal_;
  std::vector<std::int32_t> offsets_;
  std::vector<double> values_;
  std::size_t period_ = 0;
  std::vector<BayRun> bay_runs_;
};

}  // namespace dati::solver
