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
#include <cstring>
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

/// The widest front with compile-time kernels (the rigid-sleeper track's fronts are 4 wide).
constexpr unsigned kShapedFront = 6;
/// The shape key of a batch header (m pivots, r remaining; f = m + r), or kUnshaped when its front
/// is wider than kShapedFront.
constexpr unsigned kUnshaped = 64;
/// A batch header's two counts as one word: batches of one shape have the same.
inline std::uint32_t header_word(const std::byte* at) {
  std::uint32_t word;
  std::memcpy(&word, at, sizeof word);
  return word;
}
inline unsigned shape_key(const std::byte* at) {
  std::uint16_t counts[2];
  std::memcpy(counts, at, sizeof counts);
  const unsigned f = unsigned{counts[0]} + counts[1];
  return f <= kShapedFront ? (unsigned{counts[0]} << 3) | f : kUnshaped;
}

/// The rows of the batch just done, kept in registers for the next batch of the same shape: its F
/// DOFs (nullptr: none yet), their addresses in b and their values as it left them. Forward, the
/// remaining rows [F - R, F) are not stored yet (the next batch takes them, or flush_carried stores
/// them); backward, every row's value is the one b holds.
template <int F, int K>
struct CarriedRows {
  const std::int32_t* dofs = nullptr;
  double* rows[F];
  double x[F][K];
};

/// True when the R DOFs at `dofs` are the carried DOFs [from, from + R).
template <int R, int F, int K>
[[gnu::always_inline]] inline bool same_dofs(const std::int32_t* dofs, const CarriedRows<F, K>& carried,
                                             int from) {
  return std::memcmp(dofs, carried.dofs + from, R * sizeof(std::int32_t)) == 0;
}

/// Rows [at, at + R) of a batch from the carried rows [from, from + R): their values, and their
/// addresses when kAddresses.
template <int R, bool kAddresses, int F, int K>
[[gnu::always_inline]] inline void take_carried(const CarriedRows<F, K>& carried, int from, int at,
                                                double* (&rows)[F], double (&x)[F][K]) {
  DATI_UNROLL
  for (int t = 0; t < R; ++t) {
    if constexpr (kAddresses) rows[at + t] = carried.rows[from + t];
    DATI_UNROLL
    for (int c = 0; c < K; ++c) x[at + t][c] = carried.x[from + t][c];
  }
}

/// Rows [at, at + Count) of a batch loaded from b: their addresses and values.
template <int Count, int F, int K>
[[gnu::always_inline]] inline void load_rows(const std::int32_t* dofs, int at, double* b, Eigen::Index stride,
                                             DofIndex base, double* (&rows)[F], double (&x)[F][K]) {
  DATI_UNROLL
  for (int t = at; t < at + Count; ++t) {
    rows[t] = row_of(b, dofs[t], base, stride);
    DATI_UNROLL
    for (int c = 0; c < K; ++c) x[t][c] = rows[t][c];
  }
}

/// Forward: stores the carried rows not stored yet, the remaining rows [F - R, F) of the last batch
/// (before a batch that does not take them, and at the end of a run).
template <int R, int F, int K>
[[gnu::always_inline]] inline void flush_carried(CarriedRows<F, K>& carried) {
  if (carried.dofs == nullptr) return;
  DATI_UNROLL
  for (int t = F - R; t < F; ++t) {
    DATI_UNROLL
    for (int c = 0; c < K; ++c) carried.rows[t][c] = carried.x[t][c];
  }
  carried.dofs = nullptr;
}

/// Forward over the batch at `at` of a compile-time shape (M pivots, front F, K columns): its layout
/// offsets are constants, the F rows are updated in registers; the operations on each value are
/// those of the general loop below, in the same order (bitwise the same results). The batch before
/// left its R remaining rows in registers, unstored: they are this batch's first rows (its pivots,
/// on a track) or its last (still remaining), and are taken from there; when they are neither, they
/// are stored first and every row is loaded. The pivots are stored; the remaining rows are left in
/// `carried`. Returns the next batch's start.
template <int M, int F, int K>
[[gnu::always_inline]] inline const std::byte* forward_shaped(const std::byte* at, double* b,
                                                              Eigen::Index stride, DofIndex base,
                                                              CarriedRows<F, K>& carried) {
  constexpr int R = F - M;
  const auto* dofs = reinterpret_cast<const std::int32_t*>(at + 4);
  const auto* v = reinterpret_cast<const double*>(at + batch_index_bytes(M, R));
  double* rows[F];
  double x[F][K];
  if constexpr (R > 0) {
    if (carried.dofs != nullptr && same_dofs<R>(dofs, carried, M)) {
      take_carried<R, true>(carried, M, 0, rows, x);
      load_rows<M, F, K>(dofs, R, b, stride, base, rows, x);
    } else if (carried.dofs != nullptr && same_dofs<R>(dofs + M, carried, M)) {
      load_rows<M, F, K>(dofs, 0, b, stride, base, rows, x);
      take_carried<R, true>(carried, M, M, rows, x);
    } else {
      flush_carried<R>(carried);
      load_rows<F, F, K>(dofs, 0, b, stride, base, rows, x);
    }
  } else {
    load_rows<F, F, K>(dofs, 0, b, stride, base, rows, x);
  }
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
  for (int t = 0; t < M; ++t) {
    DATI_UNROLL
    for (int c = 0; c < K; ++c) rows[t][c] = x[t][c];
  }
  if constexpr (R > 0) {
    carried.dofs = dofs;
    DATI_UNROLL
    for (int t = M; t < F; ++t) {
      carried.rows[t] = rows[t];
      DATI_UNROLL
      for (int c = 0; c < K; ++c) carried.x[t][c] = x[t][c];
    }
  }
  return at + batch_bytes(M, R);
}

/// Backward over the batch at `at` of a compile-time shape, pivots in reverse; as forward_shaped.
/// Its remaining rows were the batch after's (done just before, in reverse): its pivots, solved
/// there, or its remaining rows; taken from registers, they are neither loaded nor addressed (a
/// remaining row is only read). The pivots are loaded, solved and stored.
template <int M, int F, int K>
[[gnu::always_inline]] inline void backward_shaped(const std::byte* at, double* b, Eigen::Index stride,
                                                   DofIndex base, CarriedRows<F, K>& carried) {
  constexpr int R = F - M;
  const auto* dofs = reinterpret_cast<const std::int32_t*>(at + 4);
  const auto* values = reinterpret_cast<const double*>(at + batch_index_bytes(M, R));
  double* rows[F];
  double x[F][K];
  load_rows<M, F, K>(dofs, 0, b, stride, base, rows, x);
  if constexpr (R > 0) {
    if (carried.dofs != nullptr && same_dofs<R>(dofs + M, carried, 0)) {
      take_carried<R, false>(carried, 0, M, rows, x);
    } else if (carried.dofs != nullptr && same_dofs<R>(dofs + M, carried, M)) {
      take_carried<R, false>(carried, M, M, rows, x);
    } else {
      load_rows<R, F, K>(dofs, M, b, stride, base, rows, x);
    }
  }
  DATI_UNROLL
  for (int j = M - 1; j >= 0; --j) {
    const double* l = values + column_offset(static_cast<std::size_t>(j), F) + 1;  // skip 1/d_j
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
  carried.dofs = dofs;
  DATI_UNROLL
  for (int t = 0; t < F; ++t) {
    DATI_UNROLL
    for (int c = 0; c < K; ++c) carried.x[t][c] = x[t][c];
  }
}

/// Forward over the batches from `at` while they have the shape (M, F) of the first (the rows one
/// leaves carried into the next), each start pushed onto `starts` (as an offset from `begin`).
/// Returns the first batch of another shape, or `end`.
template <int M, int F, int K>
[[gnu::always_inline]] inline const std::byte* forward_run_with(const std::byte* at, const std::byte* end,
                                                                const std::byte* begin, double* b,
                                                                Eigen::Index stride, DofIndex base,
                                                                std::uint32_t*& starts) {
  const std::uint32_t header = header_word(at);
  CarriedRows<F, K> carried{};
  do {
    *starts++ = static_cast<std::uint32_t>(at - begin);
    at = forward_shaped<M, F, K>(at, b, stride, base, carried);
  } while (at < end && header_word(at) == header);
  flush_carried<F - M>(carried);
  return at;
}

/// Backward over the batch at begin + start and the ones before it while they have its shape,
/// popping their starts from `starts`; `start` becomes the last one done (0: the first batch).
template <int M, int F, int K>
[[gnu::always_inline]] inline void backward_run_with(const std::byte* begin, std::uint32_t& start, double* b,
                                                     Eigen::Index stride, DofIndex base,
                                                     std::uint32_t*& starts) {
  const std::uint32_t header = header_word(begin + start);
  CarriedRows<F, K> carried{};
  for (;;) {
    backward_shaped<M, F, K>(begin + start, b, stride, base, carried);
    if (start == 0 || header_word(begin + starts[-1]) != header) return;
    start = *--starts;
  }
}

// The runs, with b's rows contiguous (stride == K, a windowed step's single column: the row
// addresses need no multiply) or any stride.
template <int M, int F, int K>
const std::byte* forward_run(const std::byte* at, const std::byte* end, const std::byte* begin, double* b,
                             Eigen::Index stride, DofIndex base, std::uint32_t*& starts) {
  if (stride == K) return forward_run_with<M, F, K>(at, end, begin, b, K, base, starts);
  return forward_run_with<M, F, K>(at, end, begin, b, stride, base, starts);
}

template <int M, int F, int K>
void backward_run(const std::byte* begin, std::uint32_t& start, double* b, Eigen::Index stride, DofIndex base,
                  std::uint32_t*& starts) {
  if (stride == K) return backward_run_with<M, F, K>(begin, start, b, K, base, starts);
  backward_run_with<M, F, K>(begin, start, b, stride, base, starts);
}

// Every shape 1 <= M <= F <= kShapedFront, as (M, F).
// clang-format off
#define DATI_SHAPES(X) \
  X(1, 1) X(1, 2) X(2, 2) X(1, 3) X(2, 3) X(3, 3) X(1, 4) X(2, 4) X(3, 4) X(4, 4) \
  X(1, 5) X(2, 5) X(3, 5) X(4, 5) X(5, 5) X(1, 6) X(2, 6) X(3, 6) X(4, 6) X(5, 6) X(6, 6)
// clang-format on

/// forward_run from the batch at `at` when its shape has a kernel (the first batch after the run),
/// else nullptr.
template <int K>
[[gnu::always_inline]] inline const std::byte* forward_any_shape(const std::byte* at, const std::byte* end,
                                                                 const std::byte* begin, double* b,
                                                                 Eigen::Index stride, DofIndex base,
                                                                 std::uint32_t*& starts) {
  switch (shape_key(at)) {
#define DATI_FORWARD_CASE(M, F) \
  case (M << 3) | F:            \
    return forward_run<M, F, K>(at, end, begin, b, stride, base, starts);
    DATI_SHAPES(DATI_FORWARD_CASE)
#undef DATI_FORWARD_CASE
    default:
      return nullptr;
  }
}

/// backward_run from the batch at begin + start when its shape has a kernel (true), else false.
template <int K>
[[gnu::always_inline]] inline bool backward_any_shape(const std::byte* begin, std::uint32_t& start, double* b,
                                                      Eigen::Index stride, DofIndex base,
                                                      std::uint32_t*& starts) {
  switch (shape_key(begin + start)) {
#define DATI_BACKWARD_CASE(M, F)                                  \
  case (M << 3) | F:                                              \
    backward_run<M, F, K>(begin, start, b, stride, base, starts); \
    return true;
    DATI_SHAPES(DATI_BACKWARD_CASE)
#undef DATI_BACKWARD_CASE
    default:
      return false;
  }
}
#undef DATI_SHAPES

template <int K>
void forward_chunk(std::span<const std::byte> chunk, double* b, Eigen::Index stride, Eigen::Index k,
                   double* work, DofIndex base, std::uint32_t*& starts) {
  const Eigen::Index columns = Columns<K>::count(k);
  const std::byte* at = chunk.data();
  const std::byte* const end = at + chunk.size();
  double fixed[K > 0 ? K : 1];
  double* y = K > 0 ? fixed : work;
  while (at < end) {
    if constexpr (K > 0) {
      if (const std::byte* next = forward_any_shape<K>(at, end, chunk.data(), b, stride, base, starts)) {
        at = next;
        continue;
      }
    }
    *starts++ = static_cast<std::uint32_t>(at - chunk.data());
    const BatchView batch = read_batch(at);
    at = batch.end;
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
    if constexpr (K > 0) {
      if (backward_any_shape<K>(chunk.data(), start, b, stride, base, starts)) continue;
    }
    const BatchView batch = read_batch(chunk.data() + start);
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
