#pragma once
// An append-only store of variable-length records in fixed-size blocks, kept in memory or in a
// scratch file on disk. It knows nothing of what the records mean.
//
// Life cycle: append records; seal(); then read them forward, backward, or block by block, as often
// as needed. One cursor at a time reads from the store (a new cursor invalidates the old one).
//
// Layout: a record never straddles a block; each record starts 8-byte aligned inside its block, so
// its bytes may be read as doubles or integers. Every block written to the scratch file carries a
// checksum, verified when it is read back; memory mode computes none (no I/O, nothing to verify).
//
// Storage modes, with identical record bytes:
//   memory_budget == 0 : every block stays in memory; no file is created.
//   memory_budget  > 0 : blocks are written to one scratch file in `directory` (resolved by
//                        resolve_scratch_directory, scratch_location.hpp: never tmpfs/ramfs
//                        unless allowed); at most memory_budget bytes of block buffers are held (at
//                        least one block), taken only as needed: never more buffers than blocks,
//                        whatever the budget. Write-behind and read-ahead on a background thread
//                        when the budget allows two or more buffers.
// Errors: every I/O failure (directory missing or unwritable, disk full, short read, checksum
// mismatch) throws ScratchError naming the path, the offset and the system's message. The scratch
// file is removed when the store is destroyed, whether after success, error or interruption.
// An error raised on the background thread is re-thrown on the caller's thread by the next call;
// a store that has failed stays failed (every later call re-throws the same error). Misuse
// (appending after seal, reading before it, a record above max_record_bytes, a stale cursor, a
// location that was never returned) throws std::logic_error, std::length_error or std::out_of_range.
//
// Threads: a RecordStore is used from one thread at a time; its I/O thread is internal.
// Memory: blocks (memory mode) and buffers (file mode) come from huge-page-advised anonymous
// mappings; the page cache behind the scratch file is the kernel's and is not counted in the budget.
// See docs/scratch.md for the block layout, the checksum and the error messages.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>

// ScratchError, FaultInjection, StoreOptions, StoreStatistics, RecordLocation,
// remove_all_scratch_files(), live_scratch_file_count():
#include "scratch/store_types.hpp"

namespace dati::scratch {

class RecordStore {
 public:
  explicit RecordStore(const StoreOptions& options);
  ~RecordStore();
  RecordStore(const RecordStore&) = delete;
  RecordStore& operator=(const RecordStore&) = delete;

  /// Largest record that fits in a block.
  std::size_t max_record_bytes() const;

  /// Appends a copy of bytes [data, data + size). size <= max_record_bytes().
  RecordLocation append(const void* data, std::size_t size);
  /// Reserves size bytes for a record filled in place (8-byte aligned); valid until the next append
  /// or reserve. The record exists once reserved.
  std::span<std::byte> reserve(std::size_t size);
  /// Location of the most recently appended or reserved record (for records made with reserve()).
  RecordLocation last_location() const;

  /// Ends writing: flushes every block. Appending afterwards is a logic error.
  void seal();
  bool sealed() const;

  /// Drops every record and returns the store to the empty, writable state of a new store with the
  /// same options, keeping its memory for reuse: memory-mode blocks, file-mode buffers and the
  /// scratch file (its blocks are overwritten in place; seal() truncates what a smaller refill no
  /// longer uses). Refilling a cleared store therefore touches no fresh pages (a first touch costs
  /// ~10 us per 4 KiB page on the target VMs). Statistics restart at zero; every cursor made before
  /// is invalidated. Waits for the I/O thread's pending jobs. A failed store stays failed: clear()
  /// rethrows its error.
  void clear();
  /// Capacity hint before appending: room for `blocks` blocks in memory mode is mapped at once, in
  /// one mapping (pre-faulted with huge pages where the kernel supports MADV_POPULATE_WRITE), instead
  /// of growing region by region as blocks fill. A no-op in file mode (the buffers are bounded by the
  /// budget) and for blocks already held. Throws std::bad_alloc if the mapping fails.
  void reserve_blocks(std::uint64_t blocks);

  std::uint64_t record_count() const;
  std::uint64_t block_count() const;
  const StoreStatistics& statistics() const;
  /// Path of the scratch file; empty in memory mode.
  const std::filesystem::path& path() const;

  /// Reads records in append order. The span stays valid until the next call of next().
  class ForwardCursor {
   public:
    /// The next record, or an empty span (data() == nullptr) after the last.
    std::span<const std::byte> next();

   private:
    friend class RecordStore;
    explicit ForwardCursor(RecordStore* store) : store_(store) {}
    RecordStore* store_;
    std::uint64_t generation_ = 0;  ///< which read_forward()/read_backward() made this cursor
  };
  /// Reads records in reverse append order.
  class BackwardCursor {
   public:
    std::span<const std::byte> next();

   private:
    friend class RecordStore;
    explicit BackwardCursor(RecordStore* store) : store_(store) {}
    RecordStore* store_;
    std::uint64_t generation_ = 0;  ///< which read_forward()/read_backward() made this cursor
  };
  ForwardCursor read_forward();
  BackwardCursor read_backward();

  /// The record at a location returned by append/reserve (random access; loads its block). The
  /// span stays valid until the next read of any kind.
  std::span<const std::byte> read_at(RecordLocation location);

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace dati::scratch
