#pragma once
// The substitution kernels of the solve, over the bytes of a record (factor_format.hpp): forward
// (L y = b, then z = D^-1 y per pivot) and backward (L^T x = z), for all k right-hand sides of a DOF
// together. b is row-major with row stride `stride`; its first row is DOF `base` (0 for a full
// solve, the window's first DOF for a windowed one). K > 0: compile-time number of right-hand sides
// (the loops over them unroll); K == 0: k at run time, with `work` (k doubles). Header-only, so that
// the passes inline them; the order of operations is fixed (bitwise reproducible).

#include <cstddef>
#include <cstdint>
#include <span>
#include <type_traits>

#include <Eigen/Core>

#include "model/conventions.hpp"
#include "solver/linear/frontal/factor_format.hpp"

namespace dati::solver::frontal {

template <int K>
struct Columns {
  static constexpr Eigen::Index count(Eigen::Index) { return K; }
};
template <>
struct Columns<0> {
  static Eigen::Index count(Eigen::Index k) { return k; }
};

/// Row of DOF `dof` in b, whose first row is DOF `base` (0 for a full solve, the window's first DOF
/// for a windowed one).
inline double* row_of(double* b, std::int32_t dof, DofIndex base, Eigen::Index stride) {
  return b + (static_cast<Eigen::Index>(dof) - base) * stride;
}

/// True when dof lies in [low, low + size) (one unsigned compare).
inline bool in_window(std::int32_t dof, DofIndex low, std::uint64_t size) {
  return static_cast<std::uint64_t>(static_cast<std::int64_t>(dof) - low) < size;
}

// The fast kernels: every DOF the bytes reference is a row of b (a full solve, or a group of
// batches inside the window). Forward: L y = b and z = D^-1 y per pivot, in elimination order.
template <int K>
void forward_chunk(std::span<const std::byte> chunk, double* b, Eigen::Index stride, Eigen::Index k,
                   double* work, DofIndex base) {
  const Eigen::Index columns = Columns<K>::count(k);
  const std::byte* at = chunk.data();
  const std::byte* const end = at + chunk.size();
  double fixed[K > 0 ? K : 1];
  double* y = K > 0 ? fixed : work;
  while (at < end) {
    const BatchView batch = read_batch(at);
    const double* v = batch.values;
    for (std::size_t j = 0; j < batch.m; ++j) {
      const double inverse_pivot = *v++;
      double* b_j = row_of(b, batch.dofs[j], base, stride);
      for (Eigen::Index c = 0; c < columns; ++c) y[c] = b_j[c];
      for (std::size_t t = j + 1; t < batch.f; ++t) {
        const double l = *v++;
        double* b_t = row_of(b, batch.dofs[t], base, stride);
        for (Eigen::Index c = 0; c < columns; ++c) b_t[c] -= l * y[c];
      }
      for (Eigen::Index c = 0; c < columns; ++c) b_j[c] = y[c] * inverse_pivot;
    }
    at = batch.end;
  }
}

// Backward: L^T x = z, batches and pivots in reverse elimination order.
template <int K>
void backward_chunk(std::span<const std::byte> chunk, double* b, Eigen::Index stride, Eigen::Index k,
                    double* work, std::span<std::uint32_t> offsets, DofIndex base) {
  const Eigen::Index columns = Columns<K>::count(k);
  // Batches are variable-length: find their starts (headers only), then visit them in reverse.
  std::size_t batches = batch_starts(chunk, offsets);
  double fixed[K > 0 ? K : 1];
  double* x = K > 0 ? fixed : work;
  while (batches > 0) {
    const BatchView batch = read_batch(chunk.data() + offsets[--batches]);
    for (std::size_t j = batch.m; j-- > 0;) {
      const double* l = batch.values + column_offset(j, batch.f) + 1;  // skip the inverse pivot
      double* b_j = row_of(b, batch.dofs[j], base, stride);
      for (Eigen::Index c = 0; c < columns; ++c) x[c] = b_j[c];
      for (std::size_t t = j + 1; t < batch.f; ++t) {
        const double l_tj = *l++;
        const double* b_t = row_of(b, batch.dofs[t], base, stride);
        for (Eigen::Index c = 0; c < columns; ++c) x[c] -= l_tj * b_t[c];
      }
      for (Eigen::Index c = 0; c < columns; ++c) b_j[c] = x[c];
    }
  }
}

// The checked kernels, for batches that reference DOFs outside the window W = [low, low + size)
// (b's first row is DOF low): the same operations as the fast kernels, skipping every pivot whose
// DOF is outside W and every update that reads or writes a DOF outside W (the substitutions of
// L_W D_W L_W^T, L_W the factor's principal submatrix on W).
template <int K>
void forward_checked(std::span<const std::byte> bytes, double* b, Eigen::Index stride, Eigen::Index k,
                     double* work, DofIndex low, std::uint64_t size) {
  const Eigen::Index columns = Columns<K>::count(k);
  const std::byte* at = bytes.data();
  const std::byte* const end = at + bytes.size();
  double fixed[K > 0 ? K : 1];
  double* y = K > 0 ? fixed : work;
  while (at < end) {
    const BatchView batch = read_batch(at);
    const double* v = batch.values;
    for (std::size_t j = 0; j < batch.m; ++j) {
      if (!in_window(batch.dofs[j], low, size)) {
        v += batch.f - j;  // the inverse pivot and the column's f - j - 1 multipliers
        continue;
      }
      const double inverse_pivot = *v++;
      double* b_j = row_of(b, batch.dofs[j], low, stride);
      for (Eigen::Index c = 0; c < columns; ++c) y[c] = b_j[c];
      for (std::size_t t = j + 1; t < batch.f; ++t) {
        const double l = *v++;
        if (!in_window(batch.dofs[t], low, size)) continue;
        double* b_t = row_of(b, batch.dofs[t], low, stride);
        for (Eigen::Index c = 0; c < columns; ++c) b_t[c] -= l * y[c];
      }
      for (Eigen::Index c = 0; c < columns; ++c) b_j[c] = y[c] * inverse_pivot;
    }
    at = batch.end;
  }
}

template <int K>
void backward_checked(std::span<const std::byte> bytes, double* b, Eigen::Index stride, Eigen::Index k,
                      double* work, std::span<std::uint32_t> offsets, DofIndex low, std::uint64_t size) {
  const Eigen::Index columns = Columns<K>::count(k);
  std::size_t batches = batch_starts(bytes, offsets);
  double fixed[K > 0 ? K : 1];
  double* x = K > 0 ? fixed : work;
  while (batches > 0) {
    const BatchView batch = read_batch(bytes.data() + offsets[--batches]);
    for (std::size_t j = batch.m; j-- > 0;) {
      if (!in_window(batch.dofs[j], low, size)) continue;
      const double* l = batch.values + column_offset(j, batch.f) + 1;  // skip the inverse pivot
      double* b_j = row_of(b, batch.dofs[j], low, stride);
      for (Eigen::Index c = 0; c < columns; ++c) x[c] = b_j[c];
      for (std::size_t t = j + 1; t < batch.f; ++t) {
        const double l_tj = *l++;
        if (!in_window(batch.dofs[t], low, size)) continue;
        const double* b_t = row_of(b, batch.dofs[t], low, stride);
        for (Eigen::Index c = 0; c < columns; ++c) x[c] -= l_tj * b_t[c];
      }
      for (Eigen::Index c = 0; c < columns; ++c) b_j[c] = x[c];
    }
  }
}

/// Calls body(std::integral_constant<int, K>) with K = k for k in 1..8, K = 0 (run time) otherwise.
template <class Body>
void dispatch_columns(Eigen::Index k, Body&& body) {
  switch (k) {
    case 1:
      return body(std::integral_constant<int, 1>{});
    case 2:
      return body(std::integral_constant<int, 2>{});
    case 3:
      return body(std::integral_constant<int, 3>{});
    case 4:
      return body(std::integral_constant<int, 4>{});
    case 5:
      return body(std::integral_constant<int, 5>{});
    case 6:
      return body(std::integral_constant<int, 6>{});
    case 7:
      return body(std::integral_constant<int, 7>{});
    case 8:
      return body(std::integral_constant<int, 8>{});
    default:
      return body(std::integral_constant<int, 0>{});
  }
}

}  // namespace dati::solver::frontal
