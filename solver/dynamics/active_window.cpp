#include "solver/dynamics/active_window.hpp"

#include <cstdint>
#include <cstring>

#include "solver/cpu_clones.hpp"

namespace dati::solver {

namespace {

/// The magnitude's bits: a double with its sign bit cleared, as an integer (non-negative doubles
/// order as these do).
inline std::int64_t magnitude_bits(double x) {
  std::int64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  return bits & 0x7fffffffffffffffLL;
}

inline double from_bits(std::int64_t bits) {
  double x;
  std::memcpy(&x, &bits, sizeof x);
  return x;
}

}  // namespace

// Integer operations only: the x86-64-v4 clone's gain is AVX-512's 64-bit integer max (one
// instruction where AVX2 needs a compare and a blend).
DATI_CPU_CLONES std::array<double, 3> largest_magnitudes(const double* __restrict u,
                                                         const double* __restrict v,
                                                         const double* __restrict a, std::size_t rows) {
  std::int64_t largest_u = 0, largest_v = 0, largest_a = 0;
  for (std::size_t r = 0; r < rows; ++r) {
    largest_u = std::max(largest_u, magnitude_bits(u[r]));
    largest_v = std::max(largest_v, magnitude_bits(v[r]));
    largest_a = std::max(largest_a, magnitude_bits(a[r]));
  }
  return {from_bits(largest_u), from_bits(largest_v), from_bits(largest_a)};
}

}  // namespace dati::solver
