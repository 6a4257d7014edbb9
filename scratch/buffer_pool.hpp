#pragma once
// Internal to scratch/: the file-mode block buffers, bounded by the memory budget, and the least
// recently used choice of which held block to give up. A buffer holds one block at a time; the
// pool knows which block each holds and who owns it, not why (writing and read-ahead policy live
// in block_writer and block_reader).
//
// Ownership of a buffer by state: `empty`, `filling` and `ready` buffers belong to the caller's
// thread; `writing` and `reading` ones to the I/O thread until it reports the job finished (then
// `ready`, or `empty` after a failure). What is cached: every `ready` buffer holds a valid block
// (written to, or read and verified from, the file); a block is never held by two buffers.
// Threading: every member taking a lock runs with IoWorker::mutex() held; the table is also
// changed by the I/O thread (job_finished), under the same mutex.
// Memory: at most `limit` buffers of block_bytes from a huge-page-advised arena, taken one at a
// time when no held one is free (a budget far above the store's size costs nothing); kept by
// reset(), released with the pool.

#include <cstddef>
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>

#include "scratch/block_arena.hpp"
#include "scratch/io_worker.hpp"

namespace dati::scratch::detail {

enum class BufferState { empty, filling, writing, reading, ready };

class BufferPool final : public JobListener {
 public:
  /// limit >= 1: most buffers ever held. The worker is attached before the first use (it needs the
  /// pool as its listener, the pool needs it to submit).
  BufferPool(std::size_t block_bytes, std::size_t limit);
  void attach(IoWorker& worker) { worker_ = &worker; }

  std::size_t limit() const { return limit_; }
  /// Buffer index holding `block`, ready or being read into; nullopt if none.
  std::optional<std::size_t> find(std::int64_t block) const;
  /// A buffer that may be overwritten: an empty one, else a fresh one while fewer than limit() are
  /// held, else the least recently used `ready` one whose block lies outside [window_low,
  /// window_high]. With wait, blocks for I/O jobs to finish until one is (rethrowing a failure of
  /// the I/O thread); without, returns limit() when none is.
  std::size_t claim(std::unique_lock<std::mutex>& lock, std::int64_t window_low, std::int64_t window_high,
                    bool wait);

  /// Hands a claimed buffer to the caller for filling block `block`; returns its bytes.
  std::byte* start_filling(std::size_t index, std::int64_t block);
  /// Queues a filled buffer for writing (the most recently used: writes finish in order, so the
  /// oldest written buffer is reused first). Rethrows a synchronous write's error.
  void write(std::size_t index, std::unique_lock<std::mutex>& lock);
  /// Queues a read of `block` into a claimed buffer, with the given recency. Rethrows a synchronous
  /// read's error.
  void read(std::size_t index, std::int64_t block, std::uint64_t last_use,
            std::unique_lock<std::mutex>& lock);
  /// Marks a buffer as just used and returns the new recency stamp.
  std::uint64_t touch(std::size_t index) { return buffers_[index].last_use = ++use_clock_; }
  /// Waits until buffer `index` is no longer being read (or the worker failed).
  void wait_until_loaded(std::size_t index, std::unique_lock<std::mutex>& lock);
  const std::byte* bytes(std::size_t index) const { return buffers_[index].bytes; }

  /// Every buffer empty again, recency restarted; the buffers are kept. Call with no job pending.
  void reset(std::unique_lock<std::mutex>& lock);
  std::uint64_t memory_bytes() const { return static_cast<std::uint64_t>(arena_.allocated()) * block_bytes_; }

  void job_finished(const IoJob& job, bool succeeded) override;

 private:
  struct Buffer {
    std::byte* bytes;         ///< block_bytes from the arena
    std::int64_t block = -1;  ///< block held (ready), being moved (writing/reading); -1 = none
    BufferState state = BufferState::empty;
    std::uint64_t last_use = 0;  ///< for least-recently-used replacement among evictable buffers
  };
  void submit(std::size_t index, IoOperation operation, std::unique_lock<std::mutex>& lock);

  std::size_t block_bytes_;
  std::size_t limit_;
  IoWorker* worker_ = nullptr;
  BlockArena arena_;
  /// Grows one buffer at a time; a deque, so elements never move while the I/O thread holds one.
  std::deque<Buffer> buffers_;
  std::uint64_t use_clock_ = 0;
};

}  // namespace dati::scratch::detail
