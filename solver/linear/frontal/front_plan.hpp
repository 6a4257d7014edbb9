#pragma once
// The front simulation of analyze: one pass over the element stream that enters and retires DOFs
// exactly as factorize will, without numbers, giving the front's maximum width and the exact bytes
// of every factor record (batches packed into records of `chunk_capacity` bytes as factorize packs
// them, see batch_plan.hpp).

#include <cstddef>
#include <cstdint>
#include <vector>

#include "solver/linear/frontal/batch_plan.hpp"
#include "solver/linear_solver.hpp"

namespace dati::solver::frontal {

struct FrontPlan {
  std::size_t max_front = 0;  ///< widest front, in DOFs
  ChunkPlan records;          ///< planned records: sizes, chunks, batches, total bytes
};

/// last_bits: find_last_appearances' bits for this stream. Throws std::length_error for a front
/// wider than kMaxFront or a pivot whose batch does not fit one record.
FrontPlan plan_front(const MatrixStream& matrix, const std::vector<std::uint8_t>& last_bits,
                     std::size_t chunk_capacity);

}  // namespace dati::solver::frontal
