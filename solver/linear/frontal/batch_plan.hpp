#pragma once
// How eliminations are batched and batches packed into records, shared by analyze (which plans the
// records) and factorize (which fills them): both call the same code, so the planned record sizes
// are exactly the written ones.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "solver/linear/frontal/factor_format.hpp"

namespace dati::solver::frontal {

/// Splits the elimination of m pivots (r DOFs remaining after all of them) into batches that fit a
/// record of `capacity` bytes: on_batch(first, count, remaining) for consecutive pivot groups, halving
/// the count until the batch fits. Throws std::length_error when a single pivot does not fit.
template <class OnBatch>
void plan_batches(std::size_t m, std::size_t r, std::size_t capacity, OnBatch&& on_batch) {
  std::size_t done = 0;
  while (done < m) {
    std::size_t count = m - done;
    while (count > 1 && batch_bytes(count, m - done - count + r) > capacity) count = (count + 1) / 2;
    const std::size_t remaining = m - done - count + r;
    if (batch_bytes(count, remaining) > capacity) {
      throw std::length_error("FrontalSolver: one pivot with a front of " + std::to_string(1 + remaining) +
                              " DOFs needs " + std::to_string(batch_bytes(1, remaining)) +
                              " bytes, more than a record of " + std::to_string(capacity) +
                              " bytes; raise block_bytes");
    }
    on_batch(done, count, remaining);
    done += count;
  }
}

/// Accumulates batch sizes into chunks exactly as factorize fills records: a batch that does not fit
/// the current chunk's remaining `capacity` starts the next chunk.
struct ChunkPlan {
  std::size_t capacity = 0;  ///< bytes of one record
  std::size_t used = 0;
  std::size_t batches_in_chunk = 0;
  std::uint64_t total_bytes = 0;
  std::uint64_t chunks = 0;
  std::uint64_t batches = 0;
  std::size_t max_batches_per_chunk = 0;
  std::uint64_t pivots = 0;  ///< pivots of all batches (count_values)
  std::uint64_t values = 0;  ///< doubles of all batches: the inverse pivots and L's entries (count_values)
  std::vector<std::uint32_t> sizes;  ///< bytes of each chunk
  void add(std::size_t bytes) {
    if (used + bytes > capacity) finish();
    used += bytes;
    ++batches_in_chunk;
    ++batches;
  }
  /// Counts a batch of m pivots with r DOFs remaining into pivots and values.
  void count_values(std::size_t m, std::size_t r) {
    pivots += m;
    values += batch_value_count(m, r);
  }
  /// Closes the current chunk (no-op when empty); call once more after the last batch.
  void finish() {
    if (used == 0) return;
    total_bytes += used;
    sizes.push_back(static_cast<std::uint32_t>(used));
    ++chunks;
    max_batches_per_chunk = std::max(max_batches_per_chunk, batches_in_chunk);
    used = 0;
    batches_in_chunk = 0;
  }
};

}  // namespace dati::solver::frontal
