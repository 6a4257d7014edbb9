#pragma once
// An append-only store of variable-length records in fixed-size blocks, kept in memory or in a
// scratch file on disk. It knows nothing of what the records mean.
//
// Life cycle: append records; seal(); then read them forward, backward, or block by block, as often
// as needed. One cursor at a time reads from the store (a new cursor invalidates the old one).
//
// Layout: a record never straddles a block; each record starts 8-byte aligned inside its block, so
// its bytes may be read as doubles or integers. Every block carries a checksum, verified on read.
//
// Storage modes, with identical record bytes:
//   memory_budget == 0 : every block stays in memory; no file is created.
//   memory_budget  > 0 : blocks are written to one scratch file in `directory`; at most
//                        memory_budget bytes of block buffers are held (at least one block), with
//                        write-behind and read-ahead on a background thread when the budget allows
//                        two or more buffers.
// Errors: every I/O failure (directory missing or unwritable, disk full, short read, checksum
// mismatch) throws ScratchError naming the path, the offset and the system's message. The scratch
// file is removed when the store is destroyed, whether after success, error or interruption.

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

struct StoreOptions {
  std::filesystem::path directory;          ///< empty = the system temp directory
  std::size_t block_bytes = std::size_t{1} << 20;  ///< fixed block size, multiple of 4096
  std::uint64_t memory_budget = 0;          ///< bytes of block buffers; 0 = keep every block in memory
  bool allow_tmpfs = false;                 ///< refuse a tmpfs/ramfs directory unless set
  std::string name = "dati";                ///< prefix of the scratch file name
};

struct StoreStatistics {
  std::uint64_t records = 0;
  std::uint64_t blocks = 0;
  std::uint64_t payload_bytes = 0;  ///< record bytes appended
  std::uint64_t bytes_written = 0;  ///< to the scratch file
  std::uint64_t bytes_read = 0;     ///< from the scratch file
};

/// Where a record lives: block number and byte offset inside the block.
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

  /// Ends writing: flushes every block. Appending afterwards is a logic error.
  void seal();
  bool sealed() const;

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
  };
  /// Reads records in reverse append order.
  class BackwardCursor {
   public:
    std::span<const std::byte> next();
   private:
    friend class RecordStore;
    explicit BackwardCursor(RecordStore* store) : store_(store) {}
    RecordStore* store_;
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
