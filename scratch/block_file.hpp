#pragma once
// Internal to scratch/: whole blocks to and from the scratch file, checksummed on the way out and
// verified on the way in (block_format.hpp). Knows blocks, not buffers, queues or threads.
//
// Threading: every member is const and works through pread/pwrite at explicit offsets, so the
// caller's thread and the I/O thread may both use one BlockFile, never on the same block at once.
// Failure: every I/O or verification failure throws ScratchError naming the path and the offset
// (docs/scratch.md, Errors); messages are built only on failure (a success allocates nothing).

#include <cstddef>
#include <cstdint>
#include <filesystem>

#include "scratch/scratch_file.hpp"
#include "scratch/store_types.hpp"

namespace dati::scratch::detail {

/// Consecutive blocks [first, first + count).
struct BlockRun {
  std::int64_t first = 0;
  std::int64_t count = 0;
};

class BlockFile {
 public:
  /// Creates the scratch file (ScratchFile: unique name in the resolved directory, registered for
  /// removal on interruption, unlinked by the destructor). Throws ScratchError.
  explicit BlockFile(const StoreOptions& options);

  std::size_t block_bytes() const { return block_bytes_; }
  const std::filesystem::path& path() const { return file_.path(); }

  /// Writes the block `data` (block_bytes, its header's used_bytes set) at block × block_bytes,
  /// after storing its checksum in the header: `data` is modified (the checksum field) and restored
  /// otherwise, also by the corrupt_block test hook, which sends one flipped byte to the file.
  void write_block(std::byte* data, std::uint64_t block) const;
  /// Reads block `block` into `data` (block_bytes) and verifies its header (magic, block index,
  /// used_bytes and last_record in range, at least one record) and its checksum; on failure `data`
  /// holds garbage and ScratchError (EIO for a corrupt block) is thrown.
  void read_block(std::byte* data, std::uint64_t block) const;
  /// Page-cache read-ahead advice (posix_fadvise WILLNEED) for each run; never fails.
  void advise(const BlockRun* runs, std::size_t count) const noexcept;
  /// Shortens (or lengthens) the file to `blocks` blocks. Throws ScratchError.
  void truncate_to(std::uint64_t blocks) const;

 private:
  std::size_t block_bytes_;
  std::int64_t corrupt_block_;  ///< FaultInjection::corrupt_block
  ScratchFile file_;
};

}  // namespace dati::scratch::detail
