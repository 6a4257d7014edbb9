#pragma once
// Internal to scratch/: the reading side of a file-mode store. Brings the block a cursor or
// read_at() needs into a pool buffer and, for a scan, keeps the blocks ahead of it coming:
//   read-ahead: the next `buffers - 1` blocks in the scan's direction that no buffer holds are
//     queued, nearest first, into buffers holding blocks outside that window (least recently used
//     first); only with the I/O thread;
//   page-cache advice: up to `buffers` blocks beyond that window (one block without a thread) are
//     advised with posix_fadvise(WILLNEED), each once per scan, in runs of consecutive blocks.
// read_at() (Direction::random) loads only its block. Policy only: the buffers are the pool's.
//
// What stays valid: the bytes acquire() returns are not touched until the next acquire().
// Threading: caller's thread only; it takes IoWorker::mutex() to talk to the pool.
// Failure: a read or verification error (of this block or of an earlier read-ahead) is rethrown.

#include <cstddef>
#include <cstdint>

#include "scratch/buffer_pool.hpp"
#include "scratch/io_worker.hpp"

namespace dati::scratch::detail {

enum class Direction { forward, backward, random };

class BlockReader {
 public:
  BlockReader(BufferPool& pool, IoWorker& worker) : pool_(pool), worker_(worker) {}

  /// The bytes of `block` (< blocks, the store's block count), loaded and verified if no buffer
  /// holds it; waits for its read.
  const std::byte* acquire(std::uint64_t block, std::uint64_t blocks, Direction direction);
  /// A new scan begins: every block may be advised again.
  void restart() { advise_next_ = kNotAdvised; }

 private:
  static constexpr std::size_t kMaxAdviceRuns = 8;
  static constexpr std::int64_t kNotAdvised = -2;
  void read_ahead(std::int64_t wanted, std::int64_t low, std::int64_t high, Direction direction,
                  std::uint64_t last_use, std::unique_lock<std::mutex>& lock);
  std::size_t plan_advice(std::int64_t wanted, std::int64_t last, Direction direction,
                          BlockRun (&runs)[kMaxAdviceRuns]);

  BufferPool& pool_;
  IoWorker& worker_;
  /// Next block to consider for page-cache advice, in the scan's direction; kNotAdvised = the scan
  /// has not been advised yet.
  std::int64_t advise_next_ = kNotAdvised;
};

}  // namespace dati::scratch::detail
