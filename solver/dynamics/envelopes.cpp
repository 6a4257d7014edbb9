#include "solver/dynamics/envelopes.hpp"

namespace dati::solver {

[[gnu::target_clones("avx2", "default")]] void fold_envelope(const double* __restrict u,
                                                             double* __restrict max, double* __restrict min,
                                                             std::size_t count) {
  for (std::size_t k = 0; k < count; ++k) {
    max[k] = std::max(max[k], u[k]);
    min[k] = std::min(min[k], u[k]);
  }
}

}  // namespace dati::solver
