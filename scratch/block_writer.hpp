#pragma once
// Internal to scratch/: the writing side of the store. Packs records into the open block (layout in
// block_format.hpp) and, when a record no longer fits, closes it: in memory mode it simply stays
// where it is; in file mode it is handed to the buffer pool for write-behind (queued for the I/O
// thread, or written at once with one buffer) and the next block is filled in another buffer,
// waiting only when every buffer is still being written.
//
// Ownership: the open block's bytes belong to the caller's thread until the block is closed.
// Threading: caller's thread only; it takes IoWorker::mutex() to talk to the pool.
// Failure: a write error of the I/O thread surfaces from the next block claimed or, at the latest,
// from seal(); MemoryBlocks throws std::bad_alloc when no memory is left.

#include <cstddef>
#include <cstdint>

#include "scratch/block_file.hpp"
#include "scratch/buffer_pool.hpp"
#include "scratch/io_worker.hpp"
#include "scratch/memory_blocks.hpp"
#include "scratch/store_types.hpp"

namespace dati::scratch::detail {

class BlockWriter {
 public:
  /// Memory mode: blocks come from, and stay in, `memory`.
  BlockWriter(std::size_t block_bytes, MemoryBlocks& memory);
  /// File mode: blocks are filled in pool buffers and written to `file` through `worker`.
  BlockWriter(std::size_t block_bytes, BufferPool& pool, IoWorker& worker, const BlockFile& file);

  /// Room for a record of `size` bytes (at most block_bytes - 40) in the open block, opening a new
  /// block when it does not fit; writes the record header and zeroes the padding, and returns the
  /// payload's first byte (8-byte aligned), valid until the next call. Counts the record.
  std::byte* place_record(std::size_t size);
  RecordLocation last_location() const { return last_location_; }

  /// Closes the open block and, in file mode, waits until every block is in the file (rethrowing a
  /// write error) and truncates blocks a larger fill before clear() left beyond the last one.
  void seal();
  /// Forgets every record (the caller has waited for the I/O jobs and reset the pool); the file's
  /// blocks stay, to be overwritten in place.
  void clear();

  std::uint64_t blocks() const { return blocks_; }  ///< closed blocks plus the open one
  std::uint64_t records() const { return records_; }
  std::uint64_t payload_bytes() const { return payload_bytes_; }

 private:
  void start_block();
  void finish_block();

  std::size_t block_bytes_;
  MemoryBlocks* memory_ = nullptr;  ///< memory mode
  BufferPool* pool_ = nullptr;      ///< file mode, with worker_ and file_
  IoWorker* worker_ = nullptr;
  const BlockFile* file_ = nullptr;

  std::uint64_t blocks_ = 0;
  std::uint64_t records_ = 0;
  std::uint64_t payload_bytes_ = 0;
  std::uint64_t file_blocks_ = 0;  ///< file mode: blocks the scratch file may hold (by seal/clear)
  // The open block; fill_ == nullptr when there is none.
  std::byte* fill_ = nullptr;
  std::size_t fill_buffer_ = 0;
  std::uint32_t fill_used_ = 0;
  std::uint32_t fill_count_ = 0;
  std::uint32_t fill_last_ = 0;
  RecordLocation last_location_{};
};

}  // namespace dati::scratch::detail
