#include "solver/dynamics/envelopes.hpp"

namespace dati::solver {

// AVX2 and baseline only, not DATI_CPU_CLONES: the loop is a gather, and an AVX-512 clone of it
// made the default case's step 4-6 % slower on this project's AMD EPYC (measured, alternating).
[[gnu::target_clones("avx2", "default")]] void fold_field(const double* __restrict u,
                                                          const std::int32_t* __restrict dofs,
                                                          double* __restrict max, double* __restrict min,
                                                          std::size_t count) {
  for (std::size_t k = 0; k < count; ++k) {
    const double value = u[dofs[k]];
    max[k] = std::max(max[k], value);
    min[k] = std::min(min[k], value);
  }
}

void fold_zero_field(double* __restrict max, double* __restrict min, std::size_t count) {
  for (std::size_t k = 0; k < count; ++k) {
    max[k] = std::max(max[k], 0.0);
    min[k] = std::min(min[k], 0.0);
  }
}

}  // namespace dati::solver
