#pragma once
// The dense elimination kernels of factorize, over the front: a dense symmetric matrix of `capacity`
// slots, column-major (a[row + column * capacity]), both triangles kept equal. Header-only so that
// the factorization's loop inlines them; plain scalar code with a fixed order of operations, so the
// results do not depend on the storage mode or on how often a kernel is inlined.

#include <cstddef>

namespace dati::solver::frontal {

// Elimination kernel. One pivot (front slot p, its inverse pivot checked and computed): writes the
// multipliers L(rest[t], p) = A(rest[t], p) / d_p, t < later, to v; applies the Schur update
// A(t, u) -= L(t, p) A(u, p) to the later DOFs, each pair once, written to both triangles; clears
// p's row and column (the free-slot invariant). Returns v past the multipliers. Later > 0: the count
// at compile time, so the loops unroll completely for the narrow fronts of a track; Later == 0: the
// count at run time, with `work` (2 * later doubles) for the pivot column and the multipliers.
// `a` is the front (slot-indexed, column-major, leading dimension `capacity`); v and work never
// overlap it.

template <int Later>
double* pivot_kernel(double* __restrict const a, const std::size_t capacity, const std::size_t p,
                     const int* __restrict const rest, const std::size_t later_at_run_time,
                     const double inverse_pivot, double* __restrict const v, double* __restrict const work) {
  constexpr bool kFixed = Later > 0;
  const std::size_t later = kFixed ? static_cast<std::size_t>(Later) : later_at_run_time;
  double fixed_work[kFixed ? 2 * Later : 1];
  double* const w = kFixed ? fixed_work : work;  // A(rest[t], p)
  double* const l = w + later;                   // L(rest[t], p)
  double* const column_p = a + p * capacity;
  for (std::size_t t = 0; t < later; ++t) {
    const double wt = column_p[rest[t]];
    w[t] = wt;
    l[t] = wt * inverse_pivot;
    v[t] = l[t];
  }
  for (std::size_t u = 0; u < later; ++u) {
    const auto slot_u = static_cast<std::size_t>(rest[u]);
    const double w_u = w[u];
    double* const column_u = a + slot_u * capacity;
    for (std::size_t t = u; t < later; ++t) {
      const auto slot_t = static_cast<std::size_t>(rest[t]);
      const double updated = column_u[slot_t] - l[t] * w_u;
      column_u[slot_t] = updated;
      a[slot_u + slot_t * capacity] = updated;
    }
  }
  for (std::size_t t = 0; t < later; ++t) {
    const auto slot_t = static_cast<std::size_t>(rest[t]);
    column_p[slot_t] = 0.0;
    a[p + slot_t * capacity] = 0.0;
  }
  column_p[p] = 0.0;
  return v + later;
}

/// Adds the upper triangle of a size x size element matrix (column-major, symmetric) to both
/// triangles of the front at the element's slots. Size > 0: fixed at compile time (unrolled).
template <int Size>
void assemble_kernel(double* __restrict const a, const std::size_t capacity,
                     const int* __restrict const slots, const double* __restrict const values,
                     const int size_at_run_time) {
  const int size = Size > 0 ? Size : size_at_run_time;
  for (int q = 0; q < size; ++q) {
    const double* const column = values + static_cast<std::ptrdiff_t>(q) * size;
    const auto slot_q = static_cast<std::size_t>(slots[q]);
    double* const front_column = a + slot_q * capacity;
    for (int p = 0; p < q; ++p) {
      const auto slot_p = static_cast<std::size_t>(slots[p]);
      front_column[slot_p] += column[p];
      a[slot_q + slot_p * capacity] += column[p];
    }
    front_column[slot_q] += column[q];
  }
}

/// Dispatches on the element size; always inlined into the elimination loop (its one caller).
[[gnu::always_inline]] inline void assemble_element(double* a, std::size_t capacity, const int* slots,
                                                    const double* values, int size) {
  switch (size) {
    case 2:
      return assemble_kernel<2>(a, capacity, slots, values, size);
    case 3:
      return assemble_kernel<3>(a, capacity, slots, values, size);
    case 4:
      return assemble_kernel<4>(a, capacity, slots, values, size);
    case 6:
      return assemble_kernel<6>(a, capacity, slots, values, size);
    case 8:
      return assemble_kernel<8>(a, capacity, slots, values, size);
    default:
      return assemble_kernel<0>(a, capacity, slots, values, size);
  }
}

/// pivot_kernel with the count fixed at compile time for later <= 7 (fronts up to 8 wide). Always
/// inlined into the elimination loop (its one caller): a call per pivot costs ~2% of a factorization.
[[gnu::always_inline]] inline double* eliminate_pivot(double* a, std::size_t capacity, std::size_t p,
                                                      const int* rest, std::size_t later,
                                                      double inverse_pivot, double* v, double* work) {
  switch (later) {
    case 0:
      a[p + p * capacity] = 0.0;
      return v;
    case 1:
      return pivot_kernel<1>(a, capacity, p, rest, later, inverse_pivot, v, work);
    case 2:
      return pivot_kernel<2>(a, capacity, p, rest, later, inverse_pivot, v, work);
    case 3:
      return pivot_kernel<3>(a, capacity, p, rest, later, inverse_pivot, v, work);
    case 4:
      return pivot_kernel<4>(a, capacity, p, rest, later, inverse_pivot, v, work);
    case 5:
      return pivot_kernel<5>(a, capacity, p, rest, later, inverse_pivot, v, work);
    case 6:
      return pivot_kernel<6>(a, capacity, p, rest, later, inverse_pivot, v, work);
    case 7:
      return pivot_kernel<7>(a, capacity, p, rest, later, inverse_pivot, v, work);
    default:
      return pivot_kernel<0>(a, capacity, p, rest, later, inverse_pivot, v, work);
  }
}

}  // namespace dati::solver::frontal
