#include "solver/sparse_ops.hpp"

#include <algorithm>
#include <cstring>
#include <functional>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace dati::solver {

namespace {

/// Combined element matrix A_m = k K + c C + m M of one prototype, entry (a, b).
double combined(const model::ElementMatrices& element, const MatrixCoefficients& c, int a, int b) {
  return c.stiffness * element.K(a, b) + c.damping * element.C(a, b) + c.mass * element.M(a, b);
}

}  // namespace

bool SupportCorrection::carries(const model::Track& track) {
  const model::SupportProfile& profile = track.supports();
  // The spacing is the rail's (its bays' elements are in the base stream as they are), not a support's.
  const bool supports_vary =
      std::any_of(profile.varied_keys().begin(), profile.varied_keys().end(),
                  [](model::SupportKey key) { return key != model::SupportKey::SleeperSpacing; });
  if (!supports_vary) return false;
  return !(track.flexible_sleepers() && (profile.varies(model::SupportKey::BallastStiffness) ||
                                         profile.varies(model::SupportKey::BallastDamping)));
}

SupportCorrection::SupportCorrection(const model::Track& track,
                                     std::span<const MatrixCoefficients> matrices) {
  if (matrices.size() > static_cast<std::size_t>(kMaxMatrices)) {
    throw std::invalid_argument("SupportCorrection: " + std::to_string(matrices.size()) +
                                " matrices; at most " + std::to_string(kMaxMatrices));
  }
  using model::SupportKey;
  count_ = static_cast<int>(matrices.size());
  const model::DofMap& dofs = track.dofs();
  sleepers_ = dofs.sleepers();
  rail_ = dofs.rail_deflection(dofs.rail_node_of_sleeper(0));
  sleeper_ = dofs.sleeper(0);
  ballast_ = dofs.ballast(0);
  stride_ = dofs.ballast(1) - ballast_;
  const model::SupportProfile& profile = track.supports();
  for (const SupportKey key : profile.varied_keys()) {
    Term term;
    term.values = profile.values(key).data();
    term.uniform = profile.uniform_value(key);
    // Which matrix the key enters: 0 stiffness, 1 damping, 2 mass.
    int matrix = 0;
    switch (key) {
      case SupportKey::PadStiffness:
        term.place = kPad, term.factor = kPadStiffness;
        break;
      case SupportKey::PadDamping:
        term.place = kPad, term.factor = kPadDamping, matrix = 1;
        break;
      case SupportKey::SleeperMass:
        term.place = kSleeperDiagonal, matrix = 2;
        break;
      case SupportKey::BallastMass:
        term.place = kBallastDiagonal, matrix = 2;
        break;
      case SupportKey::BallastStiffness:
        term.place = kBallast, term.factor = kBallastStiffness;
        break;
      case SupportKey::BallastDamping:
        term.place = kBallast, term.factor = kBallastDamping, matrix = 1;
        break;
      case SupportKey::BallastShearStiffness:
        term.place = kShear;
        break;
      case SupportKey::BallastShearDamping:
        term.place = kShear, matrix = 1;
        break;
      case SupportKey::FormationStiffness:
        term.place = kBallastDiagonal, term.factor = kFormationStiffness;
        break;
      case SupportKey::FormationDamping:
        term.place = kBallastDiagonal, term.factor = kFormationDamping, matrix = 1;
        break;
      case SupportKey::SleeperSpacing:
        continue;  // the rail elements of the bays: in the base stream as they are
    }
    bool used = false;
    for (std::size_t m = 0; m < matrices.size(); ++m) {
      const MatrixCoefficients& c = matrices[m];
      term.weight[m] = matrix == 0 ? c.stiffness : matrix == 1 ? c.damping : c.mass;
      used = used || term.weight[m] != 0.0;
    }
    if (!used) continue;
    place_[term.place] = true;
    terms_.push_back(term);
  }
  if (terms_.empty()) return;
  for (const auto& [sleeper, m] : track.defects().supports) {
    Defect d;
    d.sleeper = sleeper;
    d.factor[kPadStiffness] = m.pad_stiffness_factor;
    d.factor[kPadDamping] = m.pad_damping_factor;
    d.factor[kBallastStiffness] = m.ballast_stiffness_factor;
    d.factor[kBallastDamping] = m.ballast_damping_factor;
    d.factor[kFormationStiffness] = m.formation_stiffness_factor;
    d.factor[kFormationDamping] = m.formation_damping_factor;
    d.hanging = m.gap.has_value();
    if (!defects_.empty() && defects_.back().sleeper >= sleeper) {
      throw std::logic_error("SupportCorrection: the track's support defects are not sorted by sleeper");
    }
    defects_.push_back(d);
  }
  if (place_[kPad]) bandwidth_ = std::max(bandwidth_, sleeper_ - rail_);
  if (place_[kBallast]) bandwidth_ = std::max(bandwidth_, ballast_ - sleeper_);
  if (place_[kShear]) bandwidth_ = std::max(bandwidth_, stride_);
}

std::uint64_t SupportCorrection::bytes() const {
  return terms_.capacity() * sizeof(Term) + defects_.capacity() * sizeof(Defect);
}

SymmetricSparse SymmetricSparse::from_track(const model::Track& track,
                                            std::span<const MatrixCoefficients> matrices) {
  if (!SupportCorrection::carries(track)) return from_elements(track, matrices);
  SymmetricSparse s = assemble(track, matrices, true);
  s.correction_ = SupportCorrection(track, matrices);
  s.bandwidth_ = std::max(s.bandwidth_, s.correction_.bandwidth());
  return s;
}

SymmetricSparse SymmetricSparse::from_elements(const model::Track& track,
                                               std::span<const MatrixCoefficients> matrices) {
  return assemble(track, matrices, false);
}

namespace {

/// The distinct rows of a row-pattern matrix: each row's column offsets and values (`count` per
/// entry) looked up among the stored patterns (a hash of their bytes, then an exact comparison) and
/// added when new. Returns the row's pattern number; `added` tells whether it is new.
struct PatternTable {
  std::vector<std::uint32_t>& pattern_start;
  std::vector<std::int32_t>& offsets;
  std::vector<double>& values;
  std::size_t count;
  std::unordered_multimap<std::uint64_t, std::uint32_t> by_hash{};

  std::uint32_t find_or_add(const std::vector<std::int32_t>& row_offsets,
                            const std::vector<double>& row_values, bool& added) {
    std::uint64_t hash = 0xcbf29ce484222325ull;
    const auto fold = [&](const void* data, std::size_t bytes) {
      const auto* b = static_cast<const unsigned char*>(data);
      for (std::size_t k = 0; k < bytes; ++k) hash = (hash ^ b[k]) * 0x100000001b3ull;
    };
    fold(row_offsets.data(), row_offsets.size() * sizeof(std::int32_t));
    fold(row_values.data(), row_values.size() * sizeof(double));
    const auto [first, last] = by_hash.equal_range(hash);
    for (auto it = first; it != last; ++it) {
      const std::uint32_t p = it->second;
      const std::size_t begin = pattern_start[p], end = pattern_start[p + 1];
      if (end - begin == row_offsets.size() &&
          std::equal(row_offsets.begin(), row_offsets.end(),
                     offsets.begin() + static_cast<std::ptrdiff_t>(begin)) &&
          std::memcmp(row_values.data(), values.data() + begin * count, row_values.size() * sizeof(double)) ==
              0) {
        added = false;
        return p;
      }
    }
    const auto pattern = static_cast<std::uint32_t>(pattern_start.size() - 1);
    offsets.insert(offsets.end(), row_offsets.begin(), row_offsets.end());
    values.insert(values.end(), row_values.begin(), row_values.end());
    pattern_start.push_back(static_cast<std::uint32_t>(offsets.size()));
    by_hash.emplace(hash, pattern);
    added = true;
    return pattern;
  }
};

}  // namespace

SymmetricSparse SymmetricSparse::assemble(const model::Track& track,
                                          std::span<const MatrixCoefficients> matrices, bool base) {
  const auto stream = [&](const std::function<void(const model::ElementView&)>& visit) {
    if (base) {
      track.for_each_base_element(visit);
    } else {
      track.for_each_element(visit);
    }
  };
  SymmetricSparse s;
  s.n_ = track.dofs().size();
  s.count_ = static_cast<int>(matrices.size());
  if (s.n_ > std::numeric_limits<std::int32_t>::max()) {
    throw std::length_error("SymmetricSparse: " + std::to_string(s.n_) +
                            " DOFs exceed 32-bit column indices");
  }
  const auto n = static_cast<std::size_t>(s.n_);
  const auto count = static_cast<std::size_t>(s.count_);

  // Pass 1: each DOF's last element (the row closes there: every entry (i, j >= i) comes from an
  // element holding i).
  constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> last_element(n, kNone);
  std::uint32_t ordinal = 0;
  stream([&](const model::ElementView& view) {
    if (ordinal == kNone) throw std::length_error("SymmetricSparse: more than 2^32 - 1 elements");
    for (int a = 0; a < view.size; ++a)
      last_element[static_cast<std::size_t>(view.dofs[static_cast<std::size_t>(a)])] = ordinal;
    ++ordinal;
  });

  // Pass 2: open rows accumulate their contributions in stream order (the diagonal first); a row
  // closed at its last element is sorted by column, stripped of off-diagonal zeros and looked up
  // among the patterns (hash of its bytes, then an exact comparison).
  struct OpenRow {
    std::vector<std::int32_t> columns;
    std::vector<double> values;  ///< count per column
  };
  std::unordered_map<DofIndex, OpenRow> open;
  std::vector<OpenRow> spare;  // emptied rows, reused
  s.row_pattern_.assign(n, 0);
  s.pattern_start_.assign(1, 0);
  PatternTable patterns{s.pattern_start_, s.offsets_, s.values_, count};
  std::vector<std::size_t> order;
  std::vector<std::int32_t> row_offsets;
  std::vector<double> row_values;
  // row: merged, columns ascending (the diagonal, the smallest, first).
  const auto close_row = [&](DofIndex i, const OpenRow& row) {
    row_offsets.clear();
    row_values.clear();
    for (std::size_t k = 0; k < row.columns.size(); ++k) {
      const double* v = row.values.data() + k * count;
      const bool diagonal = row.columns[k] == i;
      if (!diagonal && std::all_of(v, v + count, [](double x) { return x == 0.0; })) continue;
      row_offsets.push_back(static_cast<std::int32_t>(row.columns[k] - i));
      row_values.insert(row_values.end(), v, v + count);
      s.bandwidth_ = std::max<DofIndex>(s.bandwidth_, row.columns[k] - i);
    }
    s.nonzeros_ += static_cast<std::int64_t>(row_offsets.size());
    bool added = false;
    const std::uint32_t pattern = patterns.find_or_add(row_offsets, row_values, added);
    s.row_pattern_[static_cast<std::size_t>(i)] = pattern;
  };
  const auto row_of = [&](DofIndex i) -> OpenRow& {
    auto it = open.find(i);
    if (it != open.end()) return it->second;
    OpenRow row;
    if (!spare.empty()) {
      row = std::move(spare.back());
      spare.pop_back();
    }
    row.columns.assign(1, static_cast<std::int32_t>(i));  // the diagonal first
    row.values.assign(count, 0.0);
    return open.emplace(i, std::move(row)).first->second;
  };
  ordinal = 0;
  stream([&](const model::ElementView& view) {
    const model::ElementMatrices& element = *view.matrices;
    for (int a = 0; a < view.size; ++a) {
      const DofIndex i = view.dofs[static_cast<std::size_t>(a)];
      OpenRow& row = row_of(i);
      for (int b = 0; b < view.size; ++b) {
        const DofIndex j = view.dofs[static_cast<std::size_t>(b)];
        if (j < i) continue;
        std::size_t slot = 0;
        if (j != i) {
          // Each contribution its own slot, in stream order (merged at close, as a CSR assembly
          // would sum them).
          slot = row.columns.size();
          row.columns.push_back(static_cast<std::int32_t>(j));
          row.values.resize(row.values.size() + count, 0.0);
        }
        for (std::size_t m = 0; m < count; ++m)
          row.values[slot * count + m] += combined(element, matrices[m], a, b);
      }
    }
    for (int a = 0; a < view.size; ++a) {
      const DofIndex i = view.dofs[static_cast<std::size_t>(a)];
      if (last_element[static_cast<std::size_t>(i)] != ordinal) continue;
      auto it = open.find(i);
      if (it == open.end()) continue;  // a DOF twice in one element closes once
      // Merge duplicates: equal columns become one entry summed in stream order.
      OpenRow& row = it->second;
      OpenRow merged;
      if (!spare.empty()) {
        merged = std::move(spare.back());
        spare.pop_back();
      }
      merged.columns.clear();
      merged.values.clear();
      order.resize(row.columns.size());
      std::iota(order.begin(), order.end(), std::size_t{0});
      std::stable_sort(order.begin(), order.end(),
                       [&](std::size_t x, std::size_t y) { return row.columns[x] < row.columns[y]; });
      for (std::size_t k = 0; k < order.size();) {
        const std::int32_t column = row.columns[order[k]];
        merged.columns.push_back(column);
        const std::size_t at = merged.values.size();
        merged.values.resize(at + count, 0.0);
        for (; k < order.size() && row.columns[order[k]] == column; ++k) {
          for (std::size_t m = 0; m < count; ++m) merged.values[at + m] += row.values[order[k] * count + m];
        }
      }
      close_row(i, merged);
      spare.push_back(std::move(merged));
      spare.push_back(std::move(row));
      open.erase(it);
    }
    ++ordinal;
  });
  for (std::size_t i = 0; i < n; ++i) {
    if (last_element[i] == kNone) {  // a DOF in no element: an empty row with a zero diagonal
      OpenRow row;
      row.columns.assign(1, static_cast<std::int32_t>(i));
      row.values.assign(count, 0.0);
      close_row(static_cast<DofIndex>(i), row);
    }
  }
  s.offsets_.shrink_to_fit();
  s.values_.shrink_to_fit();
  s.pattern_start_.shrink_to_fit();
  return s;
}

FullRows::FullRows(const SymmetricSparse& matrix) {
  const auto n = static_cast<std::size_t>(matrix.size());
  const auto count = static_cast<std::size_t>(matrix.matrices());
  const auto bandwidth = static_cast<std::size_t>(matrix.bandwidth());
  const std::uint32_t* upper_pattern = matrix.row_pattern();
  const std::uint32_t* upper_start = matrix.pattern_start();
  const std::int32_t* upper_offsets = matrix.offsets();
  const double* upper_values = matrix.values();
  row_pattern_.assign(n, 0);
  pattern_start_.assign(1, 0);
  PatternTable patterns{pattern_start_, offsets_, values_, count};
  std::vector<std::int32_t> row_offsets;
  std::vector<double> row_values;
  for (std::size_t i = 0; i < n; ++i) {
    row_offsets.clear();
    row_values.clear();
    for (std::size_t j = i > bandwidth ? i - bandwidth : 0; j < i; ++j) {
      const std::uint32_t p = upper_pattern[j];
      for (std::uint32_t e = upper_start[p] + 1; e < upper_start[p + 1]; ++e) {
        if (j + static_cast<std::size_t>(upper_offsets[e]) != i) continue;
        row_offsets.push_back(static_cast<std::int32_t>(j) - static_cast<std::int32_t>(i));
        const double* v = upper_values + static_cast<std::size_t>(e) * count;
        row_values.insert(row_values.end(), v, v + count);
      }
    }
    const auto lower_count = static_cast<std::uint32_t>(row_offsets.size());
    const std::uint32_t own = upper_pattern[i];  // the diagonal and the upper triangle, ascending
    for (std::uint32_t e = upper_start[own]; e < upper_start[own + 1]; ++e) {
      row_offsets.push_back(upper_offsets[e]);
      const double* v = upper_values + static_cast<std::size_t>(e) * count;
      row_values.insert(row_values.end(), v, v + count);
    }
    bool added = false;
    const std::uint32_t pattern = patterns.find_or_add(row_offsets, row_values, added);
    if (added) diagonal_.push_back(pattern_start_[pattern] + lower_count);
    row_pattern_[i] = pattern;
  }
  find_bay_runs();
}

void FullRows::find_bay_runs() {
  const std::size_t n = row_pattern_.size();
  const auto repeats = [&](std::size_t i, std::size_t shift) {
    return row_pattern_[i] == row_pattern_[i + shift];
  };
  // The period: the shortest shift under which at least 90 % of the rows repeat, else the one under
  // which the most do.
  std::size_t best = 0, best_count = 0;
  for (std::size_t shift = 1; shift <= kLongestPeriod && 2 * shift <= n; ++shift) {
    std::size_t count = 0;
    for (std::size_t i = 0; i + shift < n; ++i) count += repeats(i, shift) ? 1 : 0;
    if (count > best_count) {
      best = shift;
      best_count = count;
    }
    if (10 * count >= 9 * (n - shift)) break;
  }
  if (best == 0 || 2 * best_count < n) return;  // too few rows repeat for lanes to pay
  period_ = best;
  // Runs, greedily: from a row whose bay the next bay repeats, as many bays as repeat the first.
  const auto bay_repeats = [&](std::size_t first, std::size_t bay) {
    for (std::size_t t = 0; t < period_; ++t) {
      if (row_pattern_[first + t] != row_pattern_[first + bay * period_ + t]) return false;
    }
    return true;
  };
  for (std::size_t first = 0; first + 2 * period_ <= n;) {
    if (!bay_repeats(first, 1)) {
      ++first;
      continue;
    }
    std::size_t bays = 2;
    while (first + (bays + 1) * period_ <= n && bay_repeats(first, bays)) ++bays;
    bay_runs_.push_back({first, bays});
    first += bays * period_;
  }
}

std::uint64_t FullRows::bytes() const {
  return (row_pattern_.size() + pattern_start_.size() + diagonal_.size()) * sizeof(std::uint32_t) +
         offsets_.size() * sizeof(std::int32_t) + values_.size() * sizeof(double) +
         bay_runs_.size() * sizeof(BayRun);
}

std::uint64_t SymmetricSparse::bytes() const {
  return row_pattern_.size() * sizeof(std::uint32_t) + pattern_start_.size() * sizeof(std::uint32_t) +
         offsets_.size() * sizeof(std::int32_t) + values_.size() * sizeof(double) + correction_.bytes();
}

namespace {

/// The arrays of a row-pattern matrix, for the loops below.
struct Patterns {
  const std::uint32_t* row_pattern;
  const std::uint32_t* pattern_start;
  const std::int32_t* offsets;
  const double* values;
  std::size_t begin(std::size_t i) const { return pattern_start[row_pattern[i]]; }
  std::size_t end(std::size_t i) const { return pattern_start[row_pattern[i] + 1]; }
};

template <int kCount>
void multiply_fixed(std::size_t n, const Patterns& a, const double* const* x, double* y, std::size_t stride) {
  for (std::size_t i = 0; i < n; ++i) y[i * stride] = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t begin = a.begin(i), end = a.end(i);
    double xi[kCount];
    for (int m = 0; m < kCount; ++m) xi[m] = x[m][i];
    // Diagonal first.
    double sum = 0.0;
    for (int m = 0; m < kCount; ++m) sum += a.values[begin * kCount + static_cast<std::size_t>(m)] * xi[m];
    for (std::size_t e = begin + 1; e < end; ++e) {
      const std::size_t j = i + static_cast<std::size_t>(a.offsets[e]);
      const double* v = a.values + e * kCount;
      double to_j = 0.0;
      for (int m = 0; m < kCount; ++m) {
        sum += v[m] * x[m][j];
        to_j += v[m] * xi[m];
      }
      y[j * stride] += to_j;
    }
    y[i * stride] += sum;
  }
}

}  // namespace

void SymmetricSparse::multiply_base(const double* const* x, double* y, std::size_t y_stride) const {
  const auto n = static_cast<std::size_t>(n_);
  const Patterns a{row_pattern_.data(), pattern_start_.data(), offsets_.data(), values_.data()};
  switch (count_) {
    case 1:
      multiply_fixed<1>(n, a, x, y, y_stride);
      return;
    case 2:
      multiply_fixed<2>(n, a, x, y, y_stride);
      return;
    case 3:
      multiply_fixed<3>(n, a, x, y, y_stride);
      return;
    default:
      throw std::invalid_argument("SymmetricSparse::multiply: " + std::to_string(count_) +
                                  " matrices; 1 to 3 supported");
  }
}

void SymmetricSparse::multiply(const double* const* x, double* y, std::size_t y_stride) const {
  multiply_base(x, y, y_stride);
  if (correction_.empty()) return;
  correction_.apply(
      0, std::numeric_limits<std::int64_t>::max(),
      [&](int m, DofIndex p) { return x[m][static_cast<std::size_t>(p)]; },
      [&](DofIndex p, double value) { y[static_cast<std::size_t>(p) * y_stride] += value; });
}

void SymmetricSparse::multiply_combination(const double* const* vector, int vectors,
                                           const double* coefficients, double* y, std::size_t y_stride,
                                           std::size_t zero_width) const {
  if (count_ != 2 || vectors != 3) {
    throw std::invalid_argument("SymmetricSparse::multiply_combination: " + std::to_string(count_) +
                                " matrices and " + std::to_string(vectors) +
                                " vectors; only 2 and 3 are implemented");
  }
  const auto n = static_cast<std::size_t>(n_);
  const double* u = vector[0];
  const double* v = vector[1];
  const double* a = vector[2];
  const double c00 = coefficients[0], c01 = coefficients[1], c02 = coefficients[2];
  const double c10 = coefficients[3], c11 = coefficients[4], c12 = coefficients[5];
  const Patterns p{row_pattern_.data(), pattern_start_.data(), offsets_.data(), values_.data()};
  const double* values = values_.data();
  for (std::size_t i = 0; i < n; ++i) {
    double* row = y + i * y_stride;
    for (std::size_t k = 0; k < zero_width; ++k) row[k] = 0.0;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t begin = p.begin(i), end = p.end(i);
    const double x0i = c00 * u[i] + c01 * v[i] + c02 * a[i];
    const double x1i = c10 * u[i] + c11 * v[i] + c12 * a[i];
    double sum = values[2 * begin] * x0i + values[2 * begin + 1] * x1i;  // diagonal first
    for (std::size_t e = begin + 1; e < end; ++e) {
      const std::size_t j = i + static_cast<std::size_t>(p.offsets[e]);
      const double m = values[2 * e], c = values[2 * e + 1];
      sum += m * (c00 * u[j] + c01 * v[j] + c02 * a[j]) + c * (c10 * u[j] + c11 * v[j] + c12 * a[j]);
      y[j * y_stride] += m * x0i + c * x1i;
    }
    y[i * y_stride] += sum;
  }
  if (correction_.empty()) return;
  correction_.apply(
      0, std::numeric_limits<std::int64_t>::max(),
      [&](int m, DofIndex j) {
        const auto k = static_cast<std::size_t>(j);
        return m == 0 ? c00 * u[k] + c01 * v[k] + c02 * a[k] : c10 * u[k] + c11 * v[k] + c12 * a[k];
      },
      [&](DofIndex j, double value) { y[static_cast<std::size_t>(j) * y_stride] += value; });
}

double SymmetricSparse::quadratic_form(int m, const double* x) const {
  const auto n = static_cast<std::size_t>(n_);
  const auto count = static_cast<std::size_t>(count_);
  const Patterns p{row_pattern_.data(), pattern_start_.data(), offsets_.data(), values_.data()};
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t begin = p.begin(i), end = p.end(i);
    sum += values_[begin * count + static_cast<std::size_t>(m)] * x[i] * x[i];
    for (std::size_t e = begin + 1; e < end; ++e) {
      sum += 2.0 * values_[e * count + static_cast<std::size_t>(m)] * x[i] *
             x[i + static_cast<std::size_t>(offsets_[e])];
    }
  }
  correction_.for_each(
      0, std::numeric_limits<std::int64_t>::max(),
      [&](DofIndex first, DofIndex second, const double* c) {
        const double d = x[static_cast<std::size_t>(first)] - x[static_cast<std::size_t>(second)];
        sum += c[m] * d * d;
      },
      [&](DofIndex only, const double* c) {
        const double xo = x[static_cast<std::size_t>(only)];
        sum += c[m] * xo * xo;
      });
  return sum;
}

double SymmetricSparse::entry(int m, DofIndex i, DofIndex j) const {
  if (j < i) std::swap(i, j);
  const Patterns p{row_pattern_.data(), pattern_start_.data(), offsets_.data(), values_.data()};
  const auto row = static_cast<std::size_t>(i);
  double value = 0.0;
  for (std::size_t e = p.begin(row); e < p.end(row); ++e) {
    if (i + offsets_[e] == j) {
      value = values_[e * static_cast<std::size_t>(count_) + static_cast<std::size_t>(m)];
      break;
    }
  }
  const auto [first, end] = correction_.sleepers_touching(i, j + 1);
  correction_.for_each(
      first, end,
      [&](DofIndex a, DofIndex b, const double* c) {
        if (i == j && (i == a || i == b)) value += c[m];
        if (i == a && j == b) value -= c[m];
      },
      [&](DofIndex a, const double* c) {
        if (i == a && j == a) value += c[m];
      });
  return value;
}

}  // namespace dati::solver
