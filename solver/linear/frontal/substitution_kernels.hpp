#pragma once
// The substitution kernels of the solve, over the bytes of a record (factor_format.hpp): forward
// (L y = b, then z = D^-1 y per pivot) and backward (L^T x = z), for all k right-hand sides of a DOF
// together. b is row-major with row stride `stride`; its first row is DOF `base` (0 for a full
// solve, the window's first DOF for a windowed one). K > 0: compile-time number of right-hand sides
// (the loops over them unroll); K == 0: k at run time, with `work` (k doubles). Header-only, so that
// the passes inline them; the order of operations is fixed (bitwise reproducible). The forward
// kernels push each batch's start (its offset in the bytes they were given) onto `starts`; the
// backward kernels, given the same bytes in reverse order of the forward calls, pop them, so that
// the variable-length batches are visited in reverse without a scan of their headers.

#include <cstddef>
#include <cstdint>
#include <span>
#include <type_traits>

#include <Eigen/Core>

#include "model/conventions.hpp"
#include "solver/linear/frontal/factor_format.hpp"

// Complete unrolling of the compile-time shapes' loops (-O2 would keep some of them).
#define DATI_UNROLL _Pragma("GCC unroll 16")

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

/// Forward over one batch of a compile-time shape (M pivots, front F, K columns): the F rows are
/// loaded once, updated in registers and stored once; the operations on each value are those of
/// the general loop below, in the same order (bitwise the same results).
template <int M, int F, int K>
void forward_batch(const BatchView& batch, double* b, Eigen::Index stride, DofIndex base) {
  double* rows[F];
  double x[F][K];
  DATI_UNROLL
  for (int t = 0; t < F; ++t) {
    rows[t] = row_of(b, batch.dofs[t], base, stride);
    DATI_UNROLL
    for (int c = 0; c < K; ++c) x[t][c] = rows[t][c];
  }
  const double* v = batch.values;
  DATI_UNROLL
  for (int j = 0; j < M; ++j) {
    const double inverse_pivot = *v++;
    DATI_UNROLL
    for (int t = j + 1; t < F; ++t) {
      const double l = *v++;
      DATI_UNROLL
      for (int c = 0; c < K; ++c) x[t][c] -= l * x[j][c];
    }
    DATI_UNROLL
    for (int c = 0; c < K; ++c) x[j][c] *= inverse_pivot;
  }
  DATI_UNROLL
  for (int t = 0; t < F; ++t) {
    DATI_UNROLL
    for (int c = 0; c < K; ++c) rows[t][c] = x[t][c];
  }
}

/// Backward over one batch of a compile-time shape, pivots in reverse; as forward_batch.
template <int M, int F, int K>
void backward_batch(const BatchView& batch, double* b, Eigen::Index stride, DofIndex base) {
  double* rows[F];
  double x[F][K];
  DATI_UNROLL
  for (int t = 0; t < F; ++t) {
    rows[t] = row_of(b, batch.dofs[t], base, stride);
    DATI_UNROLL
    for (int c = 0; c < K; ++c) x[t][c] = rows[t][c];
  }
  DATI_UNROLL
  for (int j = M - 1; j >= 0; --j) {
    const double* l = batch.values + column_offset(static_cast<std::size_t>(j), F) + 1;  // skip 1/d_j
    DATI_UNROLL
    for (int t = j + 1; t < F; ++t) {
      const double l_tj = *l++;
      DATI_UNROLL
      for (int c = 0; c < K; ++c) x[j][c] -= l_tj * x[t][c];
    }
  }
  DATI_UNROLL
  for (int t = 0; t < M; ++t) {
    DATI_UNROLL
    for (int c = 0; c < K; ++c) rows[t][c] = x[t][c];
  }
}

/// The largest front with compile-time kernels: the rigid-sleeper track's fronts (4 with two
/// elements per bay) and a little more.
constexpr std::size_t kShapedFront = 6;

/// Calls body(std::integral_constant<int, M>, std::integral_constant<int, F>) for a batch of m
/// pivots and front f <= kShapedFront (1 <= m <= f); returns false, calling nothing, otherwise.
template <class Body>
bool dispatch_shape(std::size_t m, std::size_t f, Body&& body) {
  if (f > kShapedFront || m == 0 || m > f) return false;
  const auto with_front = [&](auto front) {
    constexpr int F = decltype(front)::value;
    switch (m) {
      case 1:
        return body(std::integral_constant<int, 1>{}, front);
      case 2:
        if constexpr (F >= 2) return body(std::integral_constant<int, 2>{}, front);
        break;
      case 3:
        if constexpr (F >= 3) return body(std::integral_constant<int, 3>{}, front);
        break;
      case 4:
        if constexpr (F >= 4) return body(std::integral_constant<int, 4>{}, front);
        break;
      case 5:
        if constexpr (F >= 5) return body(std::integral_constant<int, 5>{}, front);
        break;
      case 6:
        if constexpr (F >= 6) return body(std::integral_constant<int, 6>{}, front);
        break;
      default:
        break;
    }
  };
  switch (f) {
    case 1:
      with_front(std::integral_constant<int, 1>{});
      break;
    case 2:
      with_front(std::integral_constant<int, 2>{});
      break;
    case 3:
      with_front(std::integral_constant<int, 3>{});
      break;
    case 4:
      with_front(std::integral_constant<int, 4>{});
      break;
    case 5:
      with_front(std::integral_constant<int, 5>{});
      break;
    default:
      with_front(std::integral_constant<int, 6>{});
      break;
  }
  return true;
}

template <int K>
void forward_chunk(std::span<const std::byte> chunk, double* b, Eigen::Index stride, Eigen::Index k,
                   double* work, DofIndex base, std::uint32_t*& starts) {
  const Eigen::Index columns = Columns<K>::count(k);
  const std::byte* at = chunk.data();
  const std::byte* const end = at + chunk.size();
  double fixed[K > 0 ? K : 1];
  double* y = K > 0 ? fixed : work;
  while (at < end) {
    *starts++ = static_cast<std::uint32_t>(at - chunk.data());
    const BatchView batch = read_batch(at);
    at = batch.end;
    if constexpr (K > 0) {
      if (dispatch_shape(batch.m, batch.f, [&](auto m, auto f) {
            forward_batch<decltype(m)::value, decltype(f)::value, K>(batch, b, stride, base);
          }))
        continue;
    }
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
  }
}

// Backward: L^T x = z, batches and pivots in reverse elimination order (the batch starts the
// forward kernel pushed for these bytes, popped; the first batch's start is 0).
template <int K>
void backward_chunk(std::span<const std::byte> chunk, double* b, Eigen::Index stride, Eigen::Index k,
                    double* work, DofIndex base, std::uint32_t*& starts) {
  const Eigen::Index columns = Columns<K>::count(k);
  double fixed[K > 0 ? K : 1];
  double* x = K > 0 ? fixed : work;
  for (std::uint32_t start = 1; start != 0 && !chunk.empty();) {
    start = *--starts;
    const BatchView batch = read_batch(chunk.data() + start);
    if constexpr (K > 0) {
      if (dispatch_shape(batch.m, batch.f, [&](auto m, auto f) {
            backward_batch<decltype(m)::value, decltype(f)::value, K>(batch, b, stride, base);
          }))
        continue;
    }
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
                     double* work, DofIndex low, std::uint64_t size, std::uint32_t*& starts) {
  const Eigen::Index columns = Columns<K>::count(k);
  const std::byte* at = bytes.data();
  const std::byte* const end = at + bytes.size();
  double fixed[K > 0 ? K : 1];
  double* y = K > 0 ? fixed : work;
  while (at < end) {
    *starts++ = static_cast<std::uint32_t>(at - bytes.data());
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
                      double* work, DofIndex low, std::uint64_t size, std::uint32_t*& starts) {
  const Eigen::Index columns = Columns<K>::count(k);
  double fixed[K > 0 ? K : 1];
  double* x = K > 0 ? fixed : work;
  for (std::uint32_t start = 1; start != 0 && !bytes.empty();) {
    start = *--starts;
    const BatchView batch = read_batch(bytes.data() + start);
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

#undef DATI_UNROLL
