#pragma once
// The frontal factor's record format: what one batch of a factor record holds and how it is read.
//
// One store record is a chunk of consecutive batches. A batch is the pivots eliminated together
// after one stream element (split only when it would not fit one record):
//   uint16 m, uint16 r        m pivots, r DOFs left in the front after them
//   int32  dof[m + r]         the pivots' DOFs in elimination order, then the remaining DOFs
//   (int32 0 padding to 8 bytes)
//   for j = 0 .. m-1:  double 1 / d_j,  then double L(dof[t], dof[j]) for t = j+1 .. m+r-1
// so a batch holds m(m + r) - m(m - 1)/2 doubles after 4(1 + m + r) bytes of header and indices,
// rounded up to 8. A record starts at an 8-byte boundary (the store's contract), so every double of
// every batch is aligned.

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>

namespace dati::solver::frontal {

/// Widest front a batch header can describe (m + r in uint16).
constexpr std::size_t kMaxFront = std::numeric_limits<std::uint16_t>::max();

constexpr std::size_t round_up_8(std::size_t bytes) {
  return (bytes + 7) & ~std::size_t{7};
}

/// Bytes of the header and DOF list of a batch of m pivots with r DOFs remaining.
constexpr std::size_t batch_index_bytes(std::size_t m, std::size_t r) {
  return round_up_8(4 * (1 + m + r));
}
/// Doubles of a batch: per pivot j, 1 inverse pivot + (m + r - 1 - j) L entries.
constexpr std::size_t batch_value_count(std::size_t m, std::size_t r) {
  return m * (m + r) - m * (m - 1) / 2;
}
constexpr std::size_t batch_bytes(std::size_t m, std::size_t r) {
  return batch_index_bytes(m, r) + sizeof(double) * batch_value_count(m, r);
}
/// Offset (in doubles) of pivot j's column inside a batch's values, front f = m + r.
constexpr std::size_t column_offset(std::size_t j, std::size_t f) {
  return j * f - j * (j - 1) / 2;
}

/// A batch as read from a record: views into the record's bytes, valid while they are.
struct BatchView {
  std::size_t m;
  std::size_t f;  ///< m + r
  const std::int32_t* dofs;
  const double* values;
  const std::byte* end;  ///< the next batch's start (or the chunk's end)
};

/// `at` is a batch's start inside a record (8-byte aligned).
inline BatchView read_batch(const std::byte* at) {
  std::uint16_t counts[2];
  std::memcpy(counts, at, sizeof counts);
  BatchView batch;
  batch.m = counts[0];
  batch.f = std::size_t{counts[0]} + counts[1];
  batch.dofs = reinterpret_cast<const std::int32_t*>(at + 4);
  batch.values = reinterpret_cast<const double*>(at + batch_index_bytes(batch.m, counts[1]));
  batch.end = reinterpret_cast<const std::byte*>(batch.values + batch_value_count(batch.m, counts[1]));
  return batch;
}

}  // namespace dati::solver::frontal
