// The record store's face: validates the options, composes the layers and walks records with the
// cursors. See record_store.hpp for the contract and docs/scratch.md for the design. The layers,
// each in its own file, lowest first (a file includes only files listed before it):
//   store_types.hpp                   the public value types (options, errors, statistics)
//   block_format.hpp, checksum.cpp    the bytes of a block and its XXH3 checksum
//   block_arena                       memory for blocks
//   scratch_file, scratch_location    the scratch file and its registry, where it goes (one layer)
//   memory_blocks.hpp                 memory mode: every block in memory
//   block_file                        file mode: whole blocks to/from the file, checksummed, verified
//   io_worker                         the I/O thread, its job queue, error hand-back
//   buffer_pool                       the budgeted block buffers and their LRU
//   block_writer, block_reader        write-behind of full blocks; read-ahead and page-cache advice
#include "scratch/record_store.hpp"

#include <algorithm>
#include <cstring>
#include <mutex>
#include <optional>
#include <string>

#include "scratch/block_file.hpp"
#include "scratch/block_format.hpp"
#include "scratch/block_reader.hpp"
#include "scratch/block_writer.hpp"
#include "scratch/buffer_pool.hpp"
#include "scratch/io_worker.hpp"
#include "scratch/memory_blocks.hpp"

namespace dati::scratch {

using detail::BlockHeader;
using detail::Direction;
using detail::kBlockHeaderBytes;
using detail::kRecordHeaderBytes;
using detail::padded_to_8;
using detail::RecordHeader;

namespace {

constexpr std::size_t kPageBytes = 4096;
constexpr std::size_t kLargestBlockBytes = std::size_t{1} << 30;  // offsets inside a block are 32-bit

const StoreOptions& validated(const StoreOptions& options) {
  if (options.block_bytes < kPageBytes || options.block_bytes % kPageBytes != 0 ||
      options.block_bytes > kLargestBlockBytes) {
    throw std::invalid_argument("scratch: block_bytes = " + std::to_string(options.block_bytes) +
                                " must be a multiple of 4096 in [4096, 2^30]");
  }
  return options;
}

/// File mode: most buffers held, budget / block_bytes but at least one (a ceiling, see BufferPool).
std::size_t buffer_limit(const StoreOptions& options) {
  return static_cast<std::size_t>(std::max<std::uint64_t>(1, options.memory_budget / options.block_bytes));
}

}  // namespace

// Members are declared lowest layer first, so that they are destroyed top down: the I/O thread is
// joined before the pool it reports to and the file it uses go, and the file is unlinked last.
struct RecordStore::Impl {
  explicit Impl(const StoreOptions& store_options);

  const std::byte* acquire(std::uint64_t block, Direction direction);
  std::span<const std::byte> forward_next();
  std::span<const std::byte> backward_next();
  std::span<const std::byte> read_at(RecordLocation location);
  void clear();
  void start_scan();
  void require_sealed(const char* operation) const {
    if (!sealed) throw std::logic_error(std::string("scratch: ") + operation + " before seal()");
  }
  /// An error of the I/O thread, rethrown (after failed() the error is set for good: no lock needed).
  void rethrow_if_failed() const {
    if (worker && worker->failed()) worker->rethrow_failure();
  }

  const StoreOptions options;
  const std::size_t block_bytes;
  const bool memory_mode;

  std::optional<detail::MemoryBlocks> memory;  ///< memory mode
  std::optional<detail::BlockFile> file;       ///< file mode: file, pool, worker, reader
  std::optional<detail::BufferPool> pool;
  std::optional<detail::IoWorker> worker;
  std::optional<detail::BlockWriter> writer;  ///< both modes
  std::optional<detail::BlockReader> reader;

  bool sealed = false;
  mutable StoreStatistics snapshot;  ///< what statistics() returns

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
  } cursor;
};

RecordStore::Impl::Impl(const StoreOptions& store_options)
    : options(validated(store_options)),
      block_bytes(store_options.block_bytes),
      memory_mode(store_options.memory_budget == 0) {
  if (memory_mode) {
    memory.emplace(block_bytes);
    writer.emplace(block_bytes, *memory);
    return;
  }
  file.emplace(options);
  const std::size_t limit = buffer_limit(options);
  pool.emplace(block_bytes, limit);
  worker.emplace(*file, *pool, limit >= 2);
  pool->attach(*worker);
  writer.emplace(block_bytes, *pool, *worker, *file);
  reader.emplace(*pool, *worker);
}

void RecordStore::Impl::clear() {
  if (!memory_mode) {
    std::unique_lock lock(worker->mutex());
    worker->wait_for_all(lock);  // no job may touch a buffer from here on
    worker->rethrow_failure();
    pool->reset(lock);
    worker->reset(lock);
  }
  writer->clear();
  sealed = false;
  ++generation;  // cursors made before are stale
  start_scan();
}

void RecordStore::Impl::start_scan() {
  cursor = CursorState{};
  if (reader) reader->restart();
}

const std::byte* RecordStore::Impl::acquire(std::uint64_t block, Direction direction) {
  ++read_epoch;
  if (memory_mode) return memory->block(block);
  return reader->acquire(block, writer->blocks(), direction);
}

std::span<const std::byte> RecordStore::Impl::forward_next() {
  rethrow_if_failed();
  while (cursor.remaining == 0) {
    const std::uint64_t next = cursor.started ? cursor.block + 1 : 0;
    if (next >= writer->blocks()) return {};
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
  rethrow_if_failed();
  const std::uint64_t blocks = writer->blocks();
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
  rethrow_if_failed();
  const std::uint64_t blocks = writer->blocks();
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
  return impl_->writer->last_location();
}

std::span<std::byte> RecordStore::reserve(std::size_t size) {
  Impl& impl = *impl_;
  if (impl.sealed) throw std::logic_error("scratch: append or reserve after seal()");
  if (size > max_record_bytes()) {
    throw std::length_error("scratch: record of " + std::to_string(size) +
                            " bytes exceeds max_record_bytes() = " + std::to_string(max_record_bytes()) +
                            " (block_bytes = " + std::to_string(impl.block_bytes) + ")");
  }
  impl.rethrow_if_failed();
  return {impl.writer->place_record(size), size};
}

RecordLocation RecordStore::last_location() const {
  return impl_->writer->last_location();
}

void RecordStore::seal() {
  if (impl_->sealed) return;
  impl_->writer->seal();
  impl_->sealed = true;
}
void RecordStore::clear() {
  impl_->clear();
}
void RecordStore::reserve_blocks(std::uint64_t blocks) {
  if (impl_->memory) impl_->memory->reserve(blocks);
}
bool RecordStore::sealed() const {
  return impl_->sealed;
}
std::uint64_t RecordStore::record_count() const {
  return impl_->writer->records();
}
std::uint64_t RecordStore::block_count() const {
  return impl_->writer->blocks();
}

const StoreStatistics& RecordStore::statistics() const {
  Impl& impl = *impl_;
  StoreStatistics& snapshot = impl.snapshot;
  snapshot.records = impl.writer->records();
  snapshot.blocks = impl.writer->blocks();
  snapshot.payload_bytes = impl.writer->payload_bytes();
  if (impl.memory_mode) {
    snapshot.memory_bytes = impl.memory->memory_bytes();
    return snapshot;
  }
  std::unique_lock lock(impl.worker->mutex());  // the I/O thread updates the byte counts
  snapshot.bytes_written = impl.worker->bytes_written(lock);
  snapshot.bytes_read = impl.worker->bytes_read(lock);
  snapshot.memory_bytes = impl.pool->memory_bytes();
  return snapshot;
}

const std::filesystem::path& RecordStore::path() const {
  static const std::filesystem::path no_path;
  return impl_->file ? impl_->file->path() : no_path;
}

RecordStore::ForwardCursor RecordStore::read_forward() {
  impl_->require_sealed("read_forward");
  impl_->start_scan();
  ForwardCursor cursor(this);
  cursor.generation_ = ++impl_->generation;
  return cursor;
}

RecordStore::BackwardCursor RecordStore::read_backward() {
  impl_->require_sealed("read_backward");
  impl_->start_scan();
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
