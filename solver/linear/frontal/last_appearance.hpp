#pragma once
// The last appearance of every DOF in the element stream: the element after whose assembly the DOF
// is fully summed and eliminated. Kept as one bit per element DOF (ceil(size / 8) bytes per element,
// ~1 byte for a track's elements), in stream order; found by passes over the stream that each hold
// 8 bytes per DOF of a window of DOFs.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "solver/linear_solver.hpp"

namespace dati::solver::frontal {

/// Bytes of last-appearance bits of an element of `size` DOFs.
inline std::size_t bit_bytes(int size) {
  return (static_cast<std::size_t>(size) + 7) / 8;
}

/// True when bit p of an element's bits is set: the element is the last appearance of its DOF p.
inline bool is_last_appearance(const std::uint8_t* bits, int p) {
  return (bits[p >> 3] >> (p & 7)) & 1u;
}

constexpr std::uint64_t kFingerprintSeed = 0xcbf29ce484222325ull;

/// Folds an element's structure (size and DOFs) into a fingerprint of the stream's structure
/// (rotate-xor per DOF, one multiply per element: cheap enough for the factorization's hot loop).
/// Start from kFingerprintSeed; equal streams give equal fingerprints.
inline std::uint64_t fold_structure(std::uint64_t hash, const StreamElement& element) {
  hash ^= static_cast<std::uint64_t>(element.size);
  for (int p = 0; p < element.size; ++p) {
    hash = ((hash << 7) | (hash >> 57)) ^ static_cast<std::uint64_t>(element.dofs[p]);
  }
  return hash * 0x100000001b3ull;
}

/// What the passes find.
struct LastAppearances {
  /// Per element in stream order, bit_bytes(size) bytes: bit p set = the element is DOF p's last
  /// appearance.
  std::vector<std::uint8_t> bits;
  std::int64_t element_count = 0;
  std::uint64_t structure_fingerprint = kFingerprintSeed;  ///< fold_structure over the stream
  DofIndex missing_dof = -1;                               ///< the first DOF in no element, or -1
  std::size_t max_element_size = 0;
};

/// Fills `out` (its buffers reused) from one pass over the stream per `window` DOFs (window >= 1;
/// one pass when window >= n). The first pass validates every element. Throws
/// std::invalid_argument for a negative element size, a DOF outside [0, n) or repeated within an
/// element; std::logic_error when the stream's structure differs between two passes.
void find_last_appearances(const MatrixStream& matrix, DofIndex window, LastAppearances& out);

}  // namespace dati::solver::frontal
