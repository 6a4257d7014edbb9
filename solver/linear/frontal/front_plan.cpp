#include "solver/linear/frontal/front_plan.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "solver/linear/frontal/front_index.hpp"
#include "solver/linear/frontal/last_appearance.hpp"

namespace dati::solver::frontal {

FrontPlan plan_front(const MatrixStream& matrix, const std::vector<std::uint8_t>& last_bits,
                     std::size_t chunk_capacity) {
  FrontIndex index;
  index.reset(64);
  std::size_t front = 0;
  FrontPlan result;
  std::size_t& max_front = result.max_front;
  ChunkPlan& plan = result.records;
  plan.capacity = chunk_capacity;
  std::size_t bits_at = 0;
  matrix.for_each([&](const StreamElement& element) {
    for (int p = 0; p < element.size; ++p) {
      if (index.find(element.dofs[p]) < 0) {
        index.insert(element.dofs[p], 0);
        ++front;
      }
    }
    max_front = std::max(max_front, front);
    if (max_front > kMaxFront) {
      throw std::length_error("FrontalSolver: the front reaches " + std::to_string(max_front) +
                              " DOFs at stream element " + std::to_string(element.ordinal) + ", more than " +
                              std::to_string(kMaxFront));
    }
    std::size_t pivots = 0;
    for (int p = 0; p < element.size; ++p) {
      if (is_last_appearance(last_bits.data() + bits_at, p)) {
        index.erase(element.dofs[p]);
        ++pivots;
      }
    }
    bits_at += bit_bytes(element.size);
    if (pivots > 0) {
      plan_batches(pivots, front - pivots, chunk_capacity,
                   [&](std::size_t, std::size_t count, std::size_t remaining) {
                     plan.add(batch_bytes(count, remaining));
                     plan.count_values(count, remaining);
                   });
      front -= pivots;
    }
  });
  plan.finish();
  return result;
}

}  // namespace dati::solver::frontal
