// The record store: blocks in memory, or in a scratch file behind a small pool of block buffers
// with write-behind and read-ahead on one background I/O thread. See record_store.hpp for the
// contract and docs/scratch.md for the design.
#include "scratch/record_store.hpp"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <exception>
#include <iterator>
#include <mutex>
#include <new>
#include <optional>
#include <thread>
#include <vector>

#include "scratch/block_arena.hpp"
#include "scratch/block_format.hpp"
#include "scratch/scratch_file.hpp"

namespace dati::scratch {

using detail::BlockHeader;
using detail::kBlockHeaderBytes;
using detail::kRecordHeaderBytes;
using detail::padded_to_8;
using detail::RecordHeader;

namespace {

constexpr std::size_t kPageBytes = 4096;
constexpr std::size_t kLargestBlockBytes = std::size_t{1} << 30;  // offsets inside a block are 32-bit

void validate(const StoreOptions& options) {
  if (options.block_bytes < kPageBytes || options.block_bytes % kPageBytes != 0 ||
      options.block_bytes > kLargestBlockBytes) {
    throw std::invalid_argument("scratch: block_bytes = " + std::to_string(options.block_bytes) +
                                " must be a multiple of 4096 in [4096, 2^30]");
  }
}

enum class Direction { forward, backward, random };

/// State of a file-mode buffer. Ownership: `filling` and `ready`/`empty` buffers belong to the
/// caller's thread; `writing` and `reading` buffers to the I/O thread until it marks them done.
enum class BufferState { empty, filling, writing, reading, ready };

struct Buffer {
  std::byte* bytes;         ///< block_bytes from the arena
  std::int64_t block = -1;  ///< block held (ready), being moved (writing/reading); -1 = none
  BufferState state = BufferState::empty;
  std::uint64_t last_use = 0;  ///< for least-recently-used replacement among evictable buffers
};

}  // namespace

struct RecordStore::Impl {
  explicit Impl(const StoreOptions& store_options);
  ~Impl();

  // --- writing
  std::byte* place_record(std::size_t size);
  void start_block();
  void finish_block();
  void seal();
  void clear();

  // --- reading
  const std::byte* acquire(std::uint64_t block, Direction direction);
  std::span<const std::byte> forward_next();
  std::span<const std::byte> backward_next();
  std::span<const std::byte> read_at(RecordLocation location);
  void require_sealed(const char* operation) const;

  // --- file mode
  std::size_t claim_buffer(std::unique_lock<std::mutex>& lock, std::int64_t window_low,
                           std::int64_t window_high, bool wait);
  std::optional<std::size_t> find_block(std::int64_t block) const;
  void submit(std::size_t buffer, std::unique_lock<std::mutex>& lock);
  void run_job(std::byte* data, BufferState operation, std::uint64_t block) const;
  void write_block(std::byte* data, std::uint64_t block) const;
  void read_block(std::byte* data, std::uint64_t block) const;
  void wait_for_writes(std::unique_lock<std::mutex>& lock);
  struct BlockRun {
    std::int64_t first = 0;
    std::int64_t count = 0;
  };
  static constexpr std::size_t kMaxAdviceRuns = 8;
  std::size_t plan_advice(std::int64_t wanted, Direction direction, BlockRun (&runs)[kMaxAdviceRuns]);
  void advise(const BlockRun* runs, std::size_t count) const;
  void rethrow_failure() const {
    if (failure) std::rethrow_exception(failure);
  }
  void worker_loop();

  const StoreOptions options;
  const std::size_t block_bytes;
  const bool memory_mode;
  /// File mode: most buffers held (budget / block_bytes, at least 1). A ceiling: buffers are taken
  /// only when no held one is free, so never more than the blocks the store has had at once.
  const std::size_t buffer_limit;
  const bool threaded;  ///< file mode with >= 2 buffers: background I/O thread

  StoreStatistics statistics;          ///< caller's thread: records, blocks, payload bytes
  std::uint64_t file_blocks = 0;       ///< file mode: blocks the scratch file may hold (by seal/clear)
  std::uint64_t io_bytes_written = 0;  ///< guarded by `mutex` (the I/O thread adds to them)
  std::uint64_t io_bytes_read = 0;
  mutable StoreStatistics snapshot;  ///< what statistics() returns
  bool sealed = false;
  std::uint64_t blocks = 0;  ///< written blocks plus the open one

  // The open block being filled.
  std::byte* fill = nullptr;
  std::size_t fill_buffer = 0;
  std::uint32_t fill_used = 0;
  std::uint32_t fill_count = 0;
  std::uint32_t fill_last = 0;
  RecordLocation last_location{};

  // Memory for blocks (memory mode) or buffers (file mode, at most buffer_limit of them).
  detail::BlockArena arena;
  /// Memory mode: block i for i < blocks; entries beyond are blocks kept by clear() for reuse.
  std::vector<std::byte*> memory_blocks;

  // File mode. `buffers` grows lazily, one buffer when none is free and fewer than buffer_limit are
  // held (fresh pages cost page faults, and a large budget must not cost memory before it is
  // used); a deque, so elements never move while the I/O thread holds a reference.
  std::optional<detail::ScratchFile> file;
  std::deque<Buffer> buffers;
  /// Ring of buffer indices waiting for the I/O thread; as long as `buffers` (each buffer is queued
  /// at most once), grown with it.
  std::vector<std::size_t> queue;
  std::size_t queue_head = 0;
  std::size_t queue_size = 0;
  std::size_t jobs_in_flight = 0;  ///< queued or being performed
  mutable std::mutex mutex;
  std::condition_variable work_available;  ///< caller -> I/O thread
  std::condition_variable job_done;        ///< I/O thread -> caller
  bool stopping = false;
  /// Read-ahead advice waiting for the I/O thread (guarded by `mutex`; advice beyond is dropped).
  BlockRun pending_advice[2 * kMaxAdviceRuns];
  std::size_t pending_advice_count = 0;
  std::exception_ptr failure;  ///< first error; the store stays failed and every call rethrows it
  std::atomic<bool> failed{false};
  std::uint64_t use_clock = 0;
  std::thread worker;

  // Reading: one cursor at a time. `read_epoch` counts acquire() calls; a cursor whose block
  // pointer predates the latest acquire() (e.g. after a read_at) re-acquires its block.
  std::uint64_t generation = 0;
  std::uint64_t read_epoch = 0;
  struct CursorState {
    bool started = false;
    std::uint64_t block = 0;
    const std::byte* base = nullptr;
    std::uint64_t epoch = 0;
    std::uint32_t position = 0;   ///< forward: next RecordHeader; backward: next RecordHeader, 0 = none
    std::uint32_t remaining = 0;  ///< forward: records left in the block
    /// Next block to consider for page-cache read-ahead advice, in the cursor's direction; -2 = the
    /// cursor has not been advised yet.
    std::int64_t advise_next = -2;
  } cursor;
};

RecordStore::Impl::Impl(const StoreOptions& store_options)
    : options((validate(store_options), store_options)),
      block_bytes(store_options.block_bytes),
      memory_mode(store_options.memory_budget == 0),
      buffer_limit(memory_mode ? 0
                               : static_cast<std::size_t>(std::max<std::uint64_t>(
                                     1, store_options.memory_budget / store_options.block_bytes))),
      threaded(buffer_limit >= 2),
      arena(store_options.block_bytes, buffer_limit) {
  if (memory_mode) return;
  file.emplace(options.directory, options.name, options.allow_tmpfs, options.faults);
  if (threaded) worker = std::thread([this] { worker_loop(); });
}

RecordStore::Impl::~Impl() {
  if (worker.joinable()) {
    {
      std::lock_guard lock(mutex);
      stopping = true;
    }
    work_available.notify_all();
    worker.join();
  }
  // `file` unlinks the scratch file when the members are destroyed.
}

// ---------------------------------------------------------------------------------------------
// Writing

std::byte* RecordStore::Impl::place_record(std::size_t size) {
  const std::size_t footprint = kRecordHeaderBytes + padded_to_8(size);
  if (!fill || fill_used + footprint > block_bytes) {
    if (fill) finish_block();
    start_block();
  }
  const RecordHeader header{static_cast<std::uint32_t>(size), fill_last};
  std::memcpy(fill + fill_used, &header, sizeof header);
  fill_last = fill_used;
  const std::uint32_t payload = fill_used + static_cast<std::uint32_t>(kRecordHeaderBytes);
  std::memset(fill + payload + size, 0, padded_to_8(size) - size);  // deterministic padding
  fill_used += static_cast<std::uint32_t>(footprint);
  ++fill_count;
  ++statistics.records;
  statistics.payload_bytes += size;
  last_location = RecordLocation{blocks - 1, payload};
  return fill + payload;
}

void RecordStore::Impl::start_block() {
  if (memory_mode) {
    if (blocks == memory_blocks.size()) memory_blocks.push_back(arena.allocate());
    fill = memory_blocks[blocks];  // a block kept by clear() when there is one
  } else {
    std::unique_lock lock(mutex);
    fill_buffer = claim_buffer(lock, -1, -1, true);
    buffers[fill_buffer].state = BufferState::filling;
    buffers[fill_buffer].block = static_cast<std::int64_t>(blocks);
    fill = buffers[fill_buffer].bytes;
  }
  fill_used = static_cast<std::uint32_t>(kBlockHeaderBytes);
  fill_count = 0;
  fill_last = 0;
  ++blocks;
  statistics.blocks = blocks;
}

void RecordStore::Impl::finish_block() {
  BlockHeader header;
  header.record_count = fill_count;
  header.used_bytes = fill_used;
  header.last_record = fill_last;
  header.block_index = blocks - 1;
  detail::store_block_header(fill, header);  // checksum 0: memory mode computes none
  if (!memory_mode) {
    std::unique_lock lock(mutex);
    buffers[fill_buffer].state = BufferState::writing;
    buffers[fill_buffer].last_use = ++use_clock;  // writes finish in order: the oldest is reused first
    submit(fill_buffer, lock);                    // the checksum is computed by whoever writes the block
  }
  fill = nullptr;
}

void RecordStore::Impl::seal() {
  if (sealed) return;
  if (fill) finish_block();
  if (!memory_mode) {
    std::unique_lock lock(mutex);
    wait_for_writes(lock);
    rethrow_failure();
    // Every block [0, blocks) is now in the file. A cleared store refilled with fewer blocks drops
    // the stale ones beyond (truncating never extends: the file holds at least `blocks` blocks).
    if (file_blocks > blocks) file->truncate(blocks * block_bytes);
    file_blocks = blocks;
  }
  sealed = true;
}

void RecordStore::Impl::clear() {
  if (!memory_mode) {
    std::unique_lock lock(mutex);
    wait_for_writes(lock);  // no job may touch a buffer from here on
    rethrow_failure();
    for (Buffer& buffer : buffers) {
      buffer.state = BufferState::empty;
      buffer.block = -1;
      buffer.last_use = 0;
    }
    queue_head = 0;
    queue_size = 0;
    io_bytes_written = 0;
    io_bytes_read = 0;
    use_clock = 0;
    file_blocks = std::max(file_blocks, blocks);  // blocks [0, blocks) may have been written
  } else {
    rethrow_failure();
  }
  statistics = StoreStatistics{};
  sealed = false;
  blocks = 0;
  fill = nullptr;
  fill_buffer = 0;
  fill_used = 0;
  fill_count = 0;
  fill_last = 0;
  last_location = RecordLocation{};
  ++generation;  // cursors made before are stale
  cursor = CursorState{};
}

// ---------------------------------------------------------------------------------------------
// File mode: buffer pool and I/O

std::optional<std::size_t> RecordStore::Impl::find_block(std::int64_t block) const {
  for (std::size_t i = 0; i < buffers.size(); ++i) {
    const Buffer& buffer = buffers[i];
    if (buffer.block == block &&
        (buffer.state == BufferState::ready || buffer.state == BufferState::reading)) {
      return i;
    }
  }
  return std::nullopt;
}

// A buffer that may be overwritten: empty, or a fresh allocation while under the limit, or the
// least recently used `ready` buffer whose block lies outside [window_low, window_high]. With
// wait, blocks until one is available (rethrowing a failure of the I/O thread); without, returns
// buffer_limit when none is.
std::size_t RecordStore::Impl::claim_buffer(std::unique_lock<std::mutex>& lock, std::int64_t window_low,
                                            std::int64_t window_high, bool wait) {
  for (;;) {
    rethrow_failure();
    for (std::size_t i = 0; i < buffers.size(); ++i) {
      if (buffers[i].state == BufferState::empty) return i;
    }
    if (buffers.size() < buffer_limit) {
      buffers.push_back(Buffer{arena.allocate()});
      // Grow the ring with the pool: the waiting entries move, in order, to the front.
      std::rotate(queue.begin(), queue.begin() + static_cast<std::ptrdiff_t>(queue_head), queue.end());
      queue_head = 0;
      queue.push_back(0);
      return buffers.size() - 1;
    }
    std::size_t best = buffer_limit;
    for (std::size_t i = 0; i < buffers.size(); ++i) {
      const Buffer& buffer = buffers[i];
      const bool evictable =
          buffer.state == BufferState::ready && (buffer.block < window_low || buffer.block > window_high);
      if (evictable && (best == buffer_limit || buffer.last_use < buffers[best].last_use)) best = i;
    }
    if (best != buffer_limit || !wait) return best;
    job_done.wait(lock);
  }
}

// Hands a buffer in state writing/reading to the I/O thread, or performs the job now when there
// is no thread. Errors are recorded in `failure` and rethrown.
void RecordStore::Impl::submit(std::size_t index, std::unique_lock<std::mutex>& lock) {
  Buffer& buffer = buffers[index];
  if (threaded) {
    queue[(queue_head + queue_size) % queue.size()] = index;
    ++queue_size;
    ++jobs_in_flight;
    work_available.notify_one();
    return;
  }
  const BufferState operation = buffer.state;
  try {
    run_job(buffer.bytes, operation, static_cast<std::uint64_t>(buffer.block));
  } catch (...) {
    buffer.state = BufferState::empty;
    buffer.block = -1;
    failure = std::current_exception();
    failed.store(true, std::memory_order_release);
    throw;
  }
  buffer.state = BufferState::ready;
  (operation == BufferState::writing ? io_bytes_written : io_bytes_read) += block_bytes;
  static_cast<void>(lock);
}

void RecordStore::Impl::run_job(std::byte* data, BufferState operation, std::uint64_t block) const {
  if (operation == BufferState::writing) {
    write_block(data, block);
  } else {
    read_block(data, block);
  }
}

void RecordStore::Impl::write_block(std::byte* data, std::uint64_t block) const {
  BlockHeader header = detail::load_block_header(data);
  header.checksum = detail::block_checksum(data, header.used_bytes);
  detail::store_block_header(data, header);
  const std::uint64_t offset = block * block_bytes;
  if (static_cast<std::int64_t>(block) == options.faults.corrupt_block) {
    // Test hook: the file gets one flipped byte in the middle of the records; the buffer keeps the
    // good copy.
    const std::size_t victim = (kBlockHeaderBytes + header.used_bytes) / 2;
    data[victim] ^= std::byte{0x5a};
    try {
      file->write_exactly(data, block_bytes, offset, block);
    } catch (...) {
      data[victim] ^= std::byte{0x5a};
      throw;
    }
    data[victim] ^= std::byte{0x5a};
    return;
  }
  file->write_exactly(data, block_bytes, offset, block);
}

void RecordStore::Impl::read_block(std::byte* data, std::uint64_t block) const {
  const std::uint64_t offset = block * block_bytes;
  file->read_exactly(data, block_bytes, offset, block);
  const BlockHeader header = detail::load_block_header(data);
  // The error context is built only on failure: a successful read allocates nothing.
  const auto where = [&] {
    return "block " + std::to_string(block) + " at offset " + std::to_string(offset) + " of " +
           file->path().string();
  };
  const bool header_sane = header.magic == detail::kBlockMagic && header.block_index == block &&
                           header.used_bytes >= kBlockHeaderBytes && header.used_bytes <= block_bytes &&
                           header.used_bytes % 8 == 0 && header.record_count >= 1 &&
                           header.last_record >= kBlockHeaderBytes &&
                           header.last_record + kRecordHeaderBytes <= header.used_bytes;
  if (!header_sane) {
    throw ScratchError("scratch: corrupt header in " + where() + " (magic " + std::to_string(header.magic) +
                           ", block index " + std::to_string(header.block_index) + ", used bytes " +
                           std::to_string(header.used_bytes) + "): " + std::strerror(EIO),
                       file->path(), offset, EIO);
  }
  const std::uint64_t computed = detail::block_checksum(data, header.used_bytes);
  if (computed != header.checksum) {
    char values[80];
    std::snprintf(values, sizeof values,
                  " (stored %016llx, computed %016llx): ", static_cast<unsigned long long>(header.checksum),
                  static_cast<unsigned long long>(computed));
    throw ScratchError("scratch: checksum mismatch in " + where() + values + std::strerror(EIO), file->path(),
                       offset, EIO);
  }
}

void RecordStore::Impl::wait_for_writes(std::unique_lock<std::mutex>& lock) {
  job_done.wait(lock, [&] { return jobs_in_flight == 0; });
}

void RecordStore::Impl::worker_loop() {
  std::unique_lock lock(mutex);
  for (;;) {
    work_available.wait(lock, [&] { return stopping || queue_size > 0 || pending_advice_count > 0; });
    if (stopping) return;
    if (queue_size == 0) {  // advice only, after the jobs (a job may be what the caller waits for)
      BlockRun runs[2 * kMaxAdviceRuns];
      const std::size_t count = pending_advice_count;
      std::copy(pending_advice, pending_advice + count, runs);
      pending_advice_count = 0;
      const bool skip = failure != nullptr;
      lock.unlock();
      if (!skip) advise(runs, count);
      lock.lock();
      continue;
    }
    const std::size_t index = queue[queue_head];
    queue_head = (queue_head + 1) % queue.size();
    --queue_size;
    Buffer& buffer = buffers[index];
    const BufferState operation = buffer.state;
    const auto block = static_cast<std::uint64_t>(buffer.block);
    std::byte* const data = buffer.bytes;
    const bool skip = failure != nullptr;  // after a failure, drain the queue without I/O
    lock.unlock();
    std::exception_ptr error;
    if (!skip) {
      try {
        run_job(data, operation, block);
      } catch (...) {
        error = std::current_exception();
      }
    }
    lock.lock();
    if (error && !failure) {
      failure = error;
      failed.store(true, std::memory_order_release);
    }
    if (error || skip) {
      buffer.state = BufferState::empty;
      buffer.block = -1;
    } else {
      buffer.state = BufferState::ready;
      (operation == BufferState::writing ? io_bytes_written : io_bytes_read) += block_bytes;
    }
    --jobs_in_flight;
    job_done.notify_all();
  }
}

// ---------------------------------------------------------------------------------------------
// Reading

void RecordStore::Impl::require_sealed(const char* operation) const {
  if (!sealed) throw std::logic_error(std::string("scratch: ") + operation + " before seal()");
}

// The bytes of `block`, loaded if needed. In file mode the buffer holding it stays untouched until
// the next acquire(); with a background thread, the blocks that follow in `direction` are
// requested into the other buffers (read-ahead).
const std::byte* RecordStore::Impl::acquire(std::uint64_t block, Direction direction) {
  ++read_epoch;
  if (memory_mode) return memory_blocks[block];
  std::unique_lock lock(mutex);
  rethrow_failure();
  const auto wanted = static_cast<std::int64_t>(block);
  const auto last = static_cast<std::int64_t>(blocks) - 1;
  const auto ahead = static_cast<std::int64_t>(threaded ? buffer_limit - 1 : 0);
  std::int64_t low = wanted;
  std::int64_t high = wanted;
  if (direction == Direction::forward) high = std::min(last, wanted + ahead);
  if (direction == Direction::backward) low = std::max<std::int64_t>(0, wanted - ahead);

  std::optional<std::size_t> found = find_block(wanted);
  if (!found) {
    const std::size_t index = claim_buffer(lock, low, high, true);
    buffers[index].state = BufferState::reading;
    buffers[index].block = wanted;
    submit(index, lock);
    found = index;
  }
  Buffer& current = buffers[*found];
  current.last_use = ++use_clock;
  if (threaded) {
    // Read-ahead, nearest block first; stops when no buffer outside the window is free.
    for (std::int64_t step = 1; step <= ahead; ++step) {
      const std::int64_t next = direction == Direction::forward ? wanted + step : wanted - step;
      if (next < low || next > high) break;
      if (find_block(next)) continue;
      const std::size_t index = claim_buffer(lock, low, high, false);
      if (index == buffer_limit) break;
      buffers[index].state = BufferState::reading;
      buffers[index].block = next;
      buffers[index].last_use = use_clock;
      submit(index, lock);
    }
  }
  if (direction != Direction::random) {
    // Page-cache read-ahead beyond the buffers: the I/O thread gives the advice between its jobs
    // (the kernel's work of starting the reads stays off the caller's thread); without a thread,
    // the caller gives it, outside the lock.
    BlockRun runs[kMaxAdviceRuns];
    const std::size_t run_count = plan_advice(wanted, direction, runs);
    if (run_count > 0 && threaded) {
      for (std::size_t i = 0; i < run_count && pending_advice_count < std::size(pending_advice); ++i) {
        pending_advice[pending_advice_count++] = runs[i];
      }
      work_available.notify_one();
    } else if (run_count > 0) {
      lock.unlock();
      advise(runs, run_count);
      lock.lock();
    }
  }
  if (threaded) {
    job_done.wait(lock, [&] { return failure != nullptr || current.state != BufferState::reading; });
    rethrow_failure();
  }
  return current.bytes;
}

void RecordStore::Impl::advise(const BlockRun* runs, std::size_t count) const {
  for (std::size_t i = 0; i < count; ++i) {
    file->advise_will_need(static_cast<std::uint64_t>(runs[i].first) * block_bytes,
                           static_cast<std::uint64_t>(runs[i].count) * block_bytes);
  }
}

// Which blocks to advise (posix_fadvise WILLNEED) as a cursor reaches `wanted`: those not held in a
// buffer among the next `buffer_limit` blocks beyond the read-ahead window, each considered once
// per cursor. The kernel then reads them from the device asynchronously, several at a time, while
// the single I/O thread is busy with earlier blocks; its pread finds them in the page cache. At
// most one budget's worth of blocks is advised ahead of the window (page cache is the kernel's,
// not the process's, and is not counted in the budget). Returns the number of runs written.
std::size_t RecordStore::Impl::plan_advice(std::int64_t wanted, Direction direction,
                                           BlockRun (&runs)[kMaxAdviceRuns]) {
  const auto last = static_cast<std::int64_t>(blocks) - 1;
  const auto span = static_cast<std::int64_t>(threaded ? 2 * buffer_limit - 1 : 1);
  const std::int64_t step = direction == Direction::forward ? 1 : -1;
  const std::int64_t limit = direction == Direction::forward ? std::min(last, wanted + span)
                                                             : std::max<std::int64_t>(0, wanted - span);
  std::int64_t next = cursor.advise_next == -2 ? wanted + step : cursor.advise_next;
  if (direction == Direction::forward) next = std::max(next, wanted + 1);
  if (direction == Direction::backward) next = std::min(next, wanted - 1);
  std::size_t count = 0;
  for (; direction == Direction::forward ? next <= limit : next >= limit; next += step) {
    if (find_block(next)) continue;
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
  cursor.advise_next = next;
  return count;
}

std::span<const std::byte> RecordStore::Impl::forward_next() {
  if (failed.load(std::memory_order_acquire)) rethrow_failure();
  while (cursor.remaining == 0) {
    const std::uint64_t next = cursor.started ? cursor.block + 1 : 0;
    if (next >= blocks) return {};
    cursor.base = acquire(next, Direction::forward);
    cursor.epoch = read_epoch;
    cursor.block = next;
    cursor.started = true;
    cursor.remaining = detail::load_block_header(cursor.base).record_count;
    cursor.position = static_cast<std::uint32_t>(kBlockHeaderBytes);
  }
  if (cursor.epoch != read_epoch) {
    cursor.base = acquire(cursor.block, Direction::forward);
    cursor.epoch = read_epoch;
  }
  const RecordHeader header = detail::load_record_header(cursor.base + cursor.position);
  const std::span<const std::byte> record(cursor.base + cursor.position + kRecordHeaderBytes, header.size);
  cursor.position += static_cast<std::uint32_t>(kRecordHeaderBytes + padded_to_8(header.size));
  --cursor.remaining;
  return record;
}

std::span<const std::byte> RecordStore::Impl::backward_next() {
  if (failed.load(std::memory_order_acquire)) rethrow_failure();
  while (cursor.position == 0) {
    if (cursor.started && cursor.block == 0) return {};
    if (blocks == 0) return {};
    const std::uint64_t next = cursor.started ? cursor.block - 1 : blocks - 1;
    cursor.base = acquire(next, Direction::backward);
    cursor.epoch = read_epoch;
    cursor.block = next;
    cursor.started = true;
    cursor.position = detail::load_block_header(cursor.base).last_record;
  }
  if (cursor.epoch != read_epoch) {
    cursor.base = acquire(cursor.block, Direction::backward);
    cursor.epoch = read_epoch;
  }
  const RecordHeader header = detail::load_record_header(cursor.base + cursor.position);
  const std::span<const std::byte> record(cursor.base + cursor.position + kRecordHeaderBytes, header.size);
  cursor.position = header.previous;
  return record;
}

std::span<const std::byte> RecordStore::Impl::read_at(RecordLocation location) {
  require_sealed("read_at");
  if (failed.load(std::memory_order_acquire)) rethrow_failure();
  const auto describe = [&] {
    return "scratch: no record at block " + std::to_string(location.block) + ", offset " +
           std::to_string(location.offset) + " (the store has " + std::to_string(blocks) + " blocks)";
  };
  if (location.block >= blocks || location.offset < kBlockHeaderBytes + kRecordHeaderBytes ||
      location.offset % 8 != 0 || location.offset > block_bytes) {
    throw std::out_of_range(describe());
  }
  const std::byte* base = acquire(location.block, Direction::random);
  const BlockHeader block_header = detail::load_block_header(base);
  const RecordHeader header = detail::load_record_header(base + location.offset - kRecordHeaderBytes);
  if (location.offset > block_header.used_bytes ||
      std::uint64_t{location.offset} + header.size > block_header.used_bytes) {
    throw std::out_of_range(describe());
  }
  return {base + location.offset, header.size};
}

// ---------------------------------------------------------------------------------------------
// RecordStore

RecordStore::RecordStore(const StoreOptions& options) : impl_(std::make_unique<Impl>(options)) {}
RecordStore::~RecordStore() = default;

std::size_t RecordStore::max_record_bytes() const {
  return impl_->block_bytes - kBlockHeaderBytes - kRecordHeaderBytes;
}

RecordLocation RecordStore::append(const void* data, std::size_t size) {
  const std::span<std::byte> record = reserve(size);
  if (size > 0) std::memcpy(record.data(), data, size);
  return impl_->last_location;
}

std::span<std::byte> RecordStore::reserve(std::size_t size) {
  Impl& impl = *impl_;
  if (impl.sealed) throw std::logic_error("scratch: append or reserve after seal()");
  if (size > max_record_bytes()) {
    throw std::length_error("scratch: record of " + std::to_string(size) +
                            " bytes exceeds max_record_bytes() = " + std::to_string(max_record_bytes()) +
                            " (block_bytes = " + std::to_string(impl.block_bytes) + ")");
  }
  if (impl.failed.load(std::memory_order_acquire)) {
    std::lock_guard lock(impl.mutex);
    impl.rethrow_failure();
  }
  return {impl.place_record(size), size};
}

RecordLocation RecordStore::last_location() const {
  return impl_->last_location;
}

void RecordStore::seal() {
  impl_->seal();
}
void RecordStore::clear() {
  impl_->clear();
}
void RecordStore::reserve_blocks(std::uint64_t blocks) {
  Impl& impl = *impl_;
  if (!impl.memory_mode || blocks <= impl.memory_blocks.size()) return;
  impl.arena.reserve(static_cast<std::size_t>(blocks - impl.memory_blocks.size()));
  impl.memory_blocks.reserve(static_cast<std::size_t>(blocks));
}
bool RecordStore::sealed() const {
  return impl_->sealed;
}
std::uint64_t RecordStore::record_count() const {
  return impl_->statistics.records;
}
std::uint64_t RecordStore::block_count() const {
  return impl_->blocks;
}

const StoreStatistics& RecordStore::statistics() const {
  std::lock_guard lock(impl_->mutex);  // the I/O thread updates the byte counts
  impl_->snapshot = impl_->statistics;
  impl_->snapshot.bytes_written = impl_->io_bytes_written;
  impl_->snapshot.bytes_read = impl_->io_bytes_read;
  impl_->snapshot.memory_bytes = static_cast<std::uint64_t>(impl_->arena.allocated()) * impl_->block_bytes;
  return impl_->snapshot;
}

const std::filesystem::path& RecordStore::path() const {
  static const std::filesystem::path no_path;
  return impl_->file ? impl_->file->path() : no_path;
}

RecordStore::ForwardCursor RecordStore::read_forward() {
  impl_->require_sealed("read_forward");
  impl_->cursor = Impl::CursorState{};
  ForwardCursor cursor(this);
  cursor.generation_ = ++impl_->generation;
  return cursor;
}

RecordStore::BackwardCursor RecordStore::read_backward() {
  impl_->require_sealed("read_backward");
  impl_->cursor = Impl::CursorState{};
  BackwardCursor cursor(this);
  cursor.generation_ = ++impl_->generation;
  return cursor;
}

std::span<const std::byte> RecordStore::read_at(RecordLocation location) {
  return impl_->read_at(location);
}

std::span<const std::byte> RecordStore::ForwardCursor::next() {
  if (generation_ != store_->impl_->generation) {
    throw std::logic_error("scratch: forward cursor used after a newer cursor was created");
  }
  return store_->impl_->forward_next();
}

std::span<const std::byte> RecordStore::BackwardCursor::next() {
  if (generation_ != store_->impl_->generation) {
    throw std::logic_error("scratch: backward cursor used after a newer cursor was created");
  }
  return store_->impl_->backward_next();
}

}  // namespace dati::scratch
