#include "solver/dynamics/envelopes.hpp"

#include "solver/cpu_clones.hpp"

namespace dati::solver {

DATI_CPU_CLONES void fold_field(const double* __restrict u, const std::int32_t* __restrict dofs,
                                double* __restrict max, double* __restrict min, std::size_t count) {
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
