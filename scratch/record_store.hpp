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

#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>

namespace dati::scratch {

class ScratchError : public std::runtime_error {
 public:
  ScratchError(const std::string& what, std::filesystem::path path, std::uint64_t offset, int error_number);
  const std::filesystem::path& path() const { return path_; }
  std::uint64_t offset() const { return offset_; }
  int error_number() const { return errno_; }

 private:
  std::filesystem::path path_;
  std::uint64_t offset_;
  int errno_;
};

/// Test hook: I/O faults injected at given block numbers (-1 = none). Checked once per block moved to or
/// from the file, never per record; leave at its defaults outside tests. Ignored in memory mode.
struct FaultInjection {
  std::int64_t fail_write_at_block = -1;   ///< the pwrite of this block fails with errno_value
  std::int64_t short_write_at_block = -1;  ///< writes half of this block, then fails with errno_value
  std::int64_t fail_read_at_block = -1;    ///< the pread of this block fails with errno_value
  std::int64_t short_read_at_block = -1;   ///< the pread of this block returns half of it, then end of file
  std::int64_t corrupt_block = -1;         ///< this block reaches the file with one byte flipped
  int errno_value = EIO;                   ///< errno of the injected failures, e.g. ENOSPC or EFBIG
};

struct StoreOptions {
  /// Where the scratch file goes: resolve_scratch_directory(directory) (scratch_location.hpp; empty
  /// = the system temp directory, or /var/tmp when that is on tmpfs/ramfs; a tmpfs/ramfs directory
  /// given here is refused).
  std::filesystem::path directory;
  /// Fixed block size: a multiple of 4096 in [4096, 2^30] (else std::invalid_argument).
  std::size_t block_bytes = std::size_t{1} << 20;
  /// Bytes of block buffers; 0 = keep every block in memory. File mode holds at most
  /// max(1, memory_budget / block_bytes) buffers (a budget below one block still gets one block),
  /// each taken when no held one is free: a budget above the store's size costs nothing extra.
  std::uint64_t memory_budget = 0;
  /// Take `directory` (empty: the system temp directory) as is even on tmpfs/ramfs: no refusal, no
  /// fallback to /var/tmp. For tests whose temp directory may be a tmpfs.
  bool allow_tmpfs = false;
  std::string name = "dati";  ///< prefix of the scratch file name
  FaultInjection faults;      ///< test hook only (see FaultInjection)
};

struct StoreStatistics {
  std::uint64_t records = 0;
  std::uint64_t blocks = 0;
  std::uint64_t payload_bytes = 0;  ///< record bytes appended
  std::uint64_t bytes_written = 0;  ///< to the scratch file
  std::uint64_t bytes_read = 0;     ///< from the scratch file
  /// Bytes of block memory held: memory-mode blocks or file-mode buffers (kept by clear()).
  std::uint64_t memory_bytes = 0;
};

/// Where a record lives: block number and byte offset of the record's first payload byte inside
/// the block (a multiple of 8).
struct RecordLocation {
  std::uint64_t block = 0;
  std::uint32_t offset = 0;
};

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

/// Unlinks every live scratch file of this process (the process-wide registry of scratch paths, the
/// one piece of global state in dati: a fixed table of pre-formatted C strings guarded by atomics).
/// Meant for a SIGINT/SIGTERM handler that then calls _exit(): it only calls unlink(2), takes no lock
/// and allocates nothing. The stores stay usable in memory, but their files are gone.
void remove_all_scratch_files() noexcept;
/// Number of scratch files of this process currently registered (for tests and diagnostics).
std::size_t live_scratch_file_count() noexcept;

}  // namespace dati::scratch
