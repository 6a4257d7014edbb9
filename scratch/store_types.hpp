#pragma once
// The record store's value types, part of its public API (record_store.hpp includes this file):
// the error every I/O failure throws, the options and their test hook, the statistics, where a
// record lives, and the removal of every live scratch file on interruption. A header of its own so
// that the store's lower layers (scratch_file, block_file, block_writer) use them without including
// the store's face.

#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <filesystem>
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

/// Unlinks every live scratch file of this process (the process-wide registry of scratch paths, the
/// one piece of global state in dati: a fixed table of pre-formatted C strings guarded by atomics).
/// Meant for a SIGINT/SIGTERM handler that then calls _exit(): it only calls unlink(2), takes no lock
/// and allocates nothing. The stores stay usable in memory, but their files are gone.
void remove_all_scratch_files() noexcept;
/// Number of scratch files of this process currently registered (for tests and diagnostics).
std::size_t live_scratch_file_count() noexcept;

}  // namespace dati::scratch
