#include "solver/sparse_ops.hpp"

#include <algorithm>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

namespace dati::solver {

namespace {

/// Combined element matrix A_m = k K + c C + m M of one prototype, entry (a, b).
double combined(const model::ElementMatrices& element, const MatrixCoefficients& c, int a, int b) {
  return c.stiffness * element.K(a, b) + c.damping * element.C(a, b) + c.mass * element.M(a, b);
}

}  // namespace

SymmetricSparse SymmetricSparse::from_track(const model::Track& track,
                                            std::span<const MatrixCoefficients> matrices) {
  SymmetricSparse s;
  s.n_ = track.dofs().size();
  s.count_ = static_cast<int>(matrices.size());
  if (s.n_ > std::numeric_limits<std::int32_t>::max()) {
    throw std::length_error("SymmetricSparse: " + std::to_string(s.n_) +
                            " DOFs exceed 32-bit column indices");
  }
  const auto n = static_cast<std::size_t>(s.n_);
  const auto count = static_cast<std::size_t>(s.count_);
  const auto& prototypes = track.prototypes();

  // Pass 1: upper-triangle contributions per row, duplicates included (each DOF's diagonal is
  // guaranteed by reserving one slot per row).
  std::vector<std::int64_t> raw_start(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) raw_start[i + 1] = 1;
  track.for_each_element([&](const model::ElementView& view) {
    for (int a = 0; a < view.size; ++a) {
      for (int b = 0; b < view.size; ++b) {
        if (view.dofs[static_cast<std::size_t>(b)] > view.dofs[static_cast<std::size_t>(a)]) {
          ++raw_start[static_cast<std::size_t>(view.dofs[static_cast<std::size_t>(a)]) + 1];
        }
      }
    }
  });
  std::partial_sum(raw_start.begin(), raw_start.end(), raw_start.begin());
  const auto raw_entries = static_cast<std::size_t>(raw_start[n]);
  std::vector<std::int32_t> raw_columns(raw_entries);
  std::vector<double> raw_values(raw_entries * count, 0.0);
  std::vector<std::int64_t> fill(raw_start.begin(), raw_start.end() - 1);
  // The diagonal slot of each row comes first, accumulated in place.
  for (std::size_t i = 0; i < n; ++i)
    raw_columns[static_cast<std::size_t>(fill[i]++)] = static_cast<std::int32_t>(i);

  // Pass 2: values.
  track.for_each_element([&](const model::ElementView& view) {
    const model::ElementMatrices& element = prototypes[static_cast<std::size_t>(view.prototype)];
    for (int a = 0; a < view.size; ++a) {
      const auto i = static_cast<std::size_t>(view.dofs[static_cast<std::size_t>(a)]);
      for (int b = 0; b < view.size; ++b) {
        const auto j = static_cast<std::size_t>(view.dofs[static_cast<std::size_t>(b)]);
        if (j < i) continue;
        std::size_t slot;
        if (j == i) {
          slot = static_cast<std::size_t>(raw_start[i]);
        } else {
          slot = static_cast<std::size_t>(fill[i]++);
          raw_columns[slot] = static_cast<std::int32_t>(j);
        }
        for (std::size_t m = 0; m < count; ++m)
          raw_values[slot * count + m] += combined(element, matrices[m], a, b);
      }
    }
  });

  // Merge duplicates row by row (rows are a handful of entries), drop off-diagonal zeros.
  s.row_start_.assign(n + 1, 0);
  s.columns_.reserve(raw_entries / 2 + n);
  s.values_.reserve((raw_entries / 2 + n) * count);
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < n; ++i) {
    const auto begin = static_cast<std::size_t>(raw_start[i]),
               end = static_cast<std::size_t>(raw_start[i + 1]);
    order.resize(end - begin);
    std::iota(order.begin(), order.end(), begin);
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t x, std::size_t y) { return raw_columns[x] < raw_columns[y]; });
    for (std::size_t k = 0; k < order.size();) {
      const std::int32_t column = raw_columns[order[k]];
      const std::size_t first_value = s.values_.size();
      s.values_.resize(first_value + count, 0.0);
      for (; k < order.size() && raw_columns[order[k]] == column; ++k) {
        for (std::size_t m = 0; m < count; ++m)
          s.values_[first_value + m] += raw_values[order[k] * count + m];
      }
      const bool all_zero = std::all_of(s.values_.begin() + static_cast<std::ptrdiff_t>(first_value),
                                        s.values_.end(), [](double v) { return v == 0.0; });
      if (all_zero && static_cast<std::size_t>(column) != i) {
        s.values_.resize(first_value);
        continue;
      }
      s.columns_.push_back(column);
      s.bandwidth_ = std::max<DofIndex>(s.bandwidth_, column - static_cast<DofIndex>(i));
    }
    s.row_start_[i + 1] = static_cast<std::int64_t>(s.columns_.size());
  }
  s.columns_.shrink_to_fit();
  s.values_.shrink_to_fit();
  return s;
}

std::uint64_t SymmetricSparse::bytes() const {
  return row_start_.size() * sizeof(std::int64_t) + columns_.size() * sizeof(std::int32_t) +
         values_.size() * sizeof(double);
}

namespace {

template <int kCount>
void multiply_fixed(std::size_t n, const std::int64_t* row_start, const std::int32_t* columns,
                    const double* values, const double* const* x, double* y, std::size_t stride) {
  for (std::size_t i = 0; i < n; ++i) y[i * stride] = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto begin = static_cast<std::size_t>(row_start[i]),
               end = static_cast<std::size_t>(row_start[i + 1]);
    double xi[kCount];
    for (int m = 0; m < kCount; ++m) xi[m] = x[m][i];
    // Diagonal first.
    double sum = 0.0;
    for (int m = 0; m < kCount; ++m) sum += values[begin * kCount + static_cast<std::size_t>(m)] * xi[m];
    for (std::size_t e = begin + 1; e < end; ++e) {
      const auto j = static_cast<std::size_t>(columns[e]);
      const double* v = values + e * kCount;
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

void SymmetricSparse::multiply(const double* const* x, double* y, std::size_t y_stride) const {
  const auto n = static_cast<std::size_t>(n_);
  switch (count_) {
    case 1:
      multiply_fixed<1>(n, row_start_.data(), columns_.data(), values_.data(), x, y, y_stride);
      return;
    case 2:
      multiply_fixed<2>(n, row_start_.data(), columns_.data(), values_.data(), x, y, y_stride);
      return;
    case 3:
      multiply_fixed<3>(n, row_start_.data(), columns_.data(), values_.data(), x, y, y_stride);
      return;
    default:
      throw std::invalid_argument("SymmetricSparse::multiply: " + std::to_string(count_) +
                                  " matrices; 1 to 3 supported");
  }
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
  const std::int64_t* row_start = row_start_.data();
  const std::int32_t* columns = columns_.data();
  const double* values = values_.data();
  for (std::size_t i = 0; i < n; ++i) {
    double* row = y + i * y_stride;
    for (std::size_t k = 0; k < zero_width; ++k) row[k] = 0.0;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const auto begin = static_cast<std::size_t>(row_start[i]),
               end = static_cast<std::size_t>(row_start[i + 1]);
    const double x0i = c00 * u[i] + c01 * v[i] + c02 * a[i];
    const double x1i = c10 * u[i] + c11 * v[i] + c12 * a[i];
    double sum = values[2 * begin] * x0i + values[2 * begin + 1] * x1i;  // diagonal first
    for (std::size_t e = begin + 1; e < end; ++e) {
      const auto j = static_cast<std::size_t>(columns[e]);
      const double m = values[2 * e], c = values[2 * e + 1];
      sum += m * (c00 * u[j] + c01 * v[j] + c02 * a[j]) + c * (c10 * u[j] + c11 * v[j] + c12 * a[j]);
      y[j * y_stride] += m * x0i + c * x1i;
    }
    y[i * y_stride] += sum;
  }
}

double SymmetricSparse::quadratic_form(int m, const double* x) const {
  const auto n = static_cast<std::size_t>(n_);
  const auto count = static_cast<std::size_t>(count_);
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto begin = static_cast<std::size_t>(row_start_[i]),
               end = static_cast<std::size_t>(row_start_[i + 1]);
    sum += values_[begin * count + static_cast<std::size_t>(m)] * x[i] * x[i];
    for (std::size_t e = begin + 1; e < end; ++e) {
      sum += 2.0 * values_[e * count + static_cast<std::size_t>(m)] * x[i] *
             x[static_cast<std::size_t>(columns_[e])];
    }
  }
  return sum;
}

double SymmetricSparse::entry(int m, DofIndex i, DofIndex j) const {
  if (j < i) std::swap(i, j);
  const auto row = static_cast<std::size_t>(i);
  for (auto e = static_cast<std::size_t>(row_start_[row]); e < static_cast<std::size_t>(row_start_[row + 1]);
       ++e) {
    if (columns_[e] == j) return values_[e * static_cast<std::size_t>(count_) + static_cast<std::size_t>(m)];
  }
  return 0.0;
}

}  // namespace dati::solver
