// The reading side of a file-mode store: see block_reader.hpp for the contract.
#include "scratch/block_reader.hpp"

#include <algorithm>
#include <mutex>
#include <optional>

namespace dati::scratch::detail {

const std::byte* BlockReader::acquire(std::uint64_t block, std::uint64_t blocks, Direction direction) {
  std::unique_lock lock(worker_.mutex());
  worker_.rethrow_failure();
  const bool threaded = worker_.threaded();
  const auto wanted = static_cast<std::int64_t>(block);
  const auto last = static_cast<std::int64_t>(blocks) - 1;
  const auto ahead = static_cast<std::int64_t>(threaded ? pool_.limit() - 1 : 0);
  std::int64_t low = wanted;
  std::int64_t high = wanted;
  if (direction == Direction::forward) high = std::min(last, wanted + ahead);
  if (direction == Direction::backward) low = std::max<std::int64_t>(0, wanted - ahead);

  std::optional<std::size_t> found = pool_.find(wanted);
  if (!found) {
    const std::size_t index = pool_.claim(lock, low, high, true);
    pool_.read(index, wanted, 0, lock);
    found = index;
  }
  const std::uint64_t now = pool_.touch(*found);
  if (threaded) read_ahead(wanted, low, high, direction, now, lock);
  if (direction != Direction::random) {
    // Page-cache read-ahead beyond the buffers: the I/O thread gives the advice between its jobs
    // (the kernel's work of starting the reads stays off the caller's thread); without a thread,
    // the caller gives it, outside the lock.
    BlockRun runs[kMaxAdviceRuns];
    const std::size_t run_count = plan_advice(wanted, last, direction, runs);
    worker_.advise(runs, run_count, lock);
  }
  if (threaded) {
    pool_.wait_until_loaded(*found, lock);
    worker_.rethrow_failure();
  }
  return pool_.bytes(*found);
}

// Read-ahead into the buffers, nearest block first; stops when no buffer outside the window
// [low, high] is free.
void BlockReader::read_ahead(std::int64_t wanted, std::int64_t low, std::int64_t high, Direction direction,
                             std::uint64_t last_use, std::unique_lock<std::mutex>& lock) {
  const auto ahead = static_cast<std::int64_t>(pool_.limit() - 1);
  for (std::int64_t step = 1; step <= ahead; ++step) {
    const std::int64_t next = direction == Direction::forward ? wanted + step : wanted - step;
    if (next < low || next > high) break;
    if (pool_.find(next)) continue;
    const std::size_t index = pool_.claim(lock, low, high, false);
    if (index == pool_.limit()) break;
    pool_.read(index, next, last_use, lock);
  }
}

// Which blocks to advise (posix_fadvise WILLNEED) as a scan reaches `wanted`: those not held in a
// buffer among the next `limit` blocks beyond the read-ahead window, each considered once per
// scan. The kernel then reads them from the device asynchronously, several at a time, while the
// single I/O thread is busy with earlier blocks; its pread finds them in the page cache. At most one
// budget's worth of blocks is advised ahead of the window (page cache is the kernel's, not the
// process's, and is not counted in the budget). Returns the number of runs written.
std::size_t BlockReader::plan_advice(std::int64_t wanted, std::int64_t last, Direction direction,
                                     BlockRun (&runs)[kMaxAdviceRuns]) {
  const auto span = static_cast<std::int64_t>(worker_.threaded() ? 2 * pool_.limit() - 1 : 1);
  const std::int64_t step = direction == Direction::forward ? 1 : -1;
  const std::int64_t limit = direction == Direction::forward ? std::min(last, wanted + span)
                                                             : std::max<std::int64_t>(0, wanted - span);
  std::int64_t next = advise_next_ == kNotAdvised ? wanted + step : advise_next_;
  if (direction == Direction::forward) next = std::max(next, wanted + 1);
  if (direction == Direction::backward) next = std::min(next, wanted - 1);
  std::size_t count = 0;
  for (; direction == Direction::forward ? next <= limit : next >= limit; next += step) {
    if (pool_.find(next)) continue;
    BlockRun* run = count > 0 ? &runs[count - 1] : nullptr;
    const bool extends = run != nullptr && (direction == Direction::forward ? run->first + run->count == next
                                                                            : run->first - 1 == next);
    if (extends) {
      if (direction == Direction::backward) --run->first;
      ++run->count;
    } else {
      if (count == kMaxAdviceRuns) break;  // the rest is advised at the next block
      runs[count++] = BlockRun{next, 1};
    }
  }
  advise_next_ = next;
  return count;
}

}  // namespace dati::scratch::detail
