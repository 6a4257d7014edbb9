#pragma once
// Internal to scratch/: one scratch file, created unique in a directory, registered for removal on
// interruption, unlinked by the destructor. All I/O is pread/pwrite at explicit offsets, so one
// file may be used from the caller's thread and the background I/O thread alike (never the same
// bytes at once: the store hands each buffer to one thread at a time).

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

#include "scratch/store_types.hpp"

namespace dati::scratch::detail {

/// What statfs says of a directory: error_number != 0 when it fails; memory = "tmpfs" / "ramfs"
/// for a file system in memory, nullptr otherwise.
struct FilesystemCheck {
  int error_number = 0;
  const char* memory = nullptr;
};
FilesystemCheck examine_directory(const std::filesystem::path& directory);
/// std::filesystem::temp_directory_path() (TMPDIR, else /tmp), or ScratchError.
std::filesystem::path system_temp_directory();
/// Throw the ScratchError for a directory statfs refused / a requested directory on tmpfs or ramfs.
[[noreturn]] void throw_unusable_directory(const std::filesystem::path& directory, int error_number);
[[noreturn]] void throw_memory_directory(const std::filesystem::path& directory, const char* memory);

class ScratchFile {
 public:
  /// Creates "<directory>/<name>-XXXXXX" with mkostemp (O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC,
  /// mode 0600). The directory is resolve_scratch_directory(directory) (scratch_location.hpp: an
  /// empty one is the system temp directory, or /var/tmp when that is on tmpfs/ramfs); with
  /// allow_tmpfs, `directory` (empty: the system temp directory) is taken as is, tmpfs or not.
  /// Throws ScratchError if the directory is missing, not a directory, unwritable, or refused.
  ScratchFile(const std::filesystem::path& directory, const std::string& name, bool allow_tmpfs,
              const FaultInjection& faults);
  ~ScratchFile();  ///< closes and unlinks the file; never throws
  ScratchFile(const ScratchFile&) = delete;
  ScratchFile& operator=(const ScratchFile&) = delete;

  const std::filesystem::path& path() const { return path_; }

  /// Writes exactly `bytes` at `offset` (retrying partial writes and EINTR) or throws ScratchError.
  /// `block` is only used to match the fault-injection hook.
  void write_exactly(const std::byte* data, std::size_t bytes, std::uint64_t offset,
                     std::uint64_t block) const;
  /// Reads exactly `bytes` at `offset` or throws ScratchError (an early end of file is a short read).
  void read_exactly(std::byte* data, std::size_t bytes, std::uint64_t offset, std::uint64_t block) const;
  /// Advises the kernel that [offset, offset + bytes) will be read soon (posix_fadvise WILLNEED:
  /// asynchronous read-ahead into the page cache). Advice only: never throws, errors are ignored.
  void advise_will_need(std::uint64_t offset, std::uint64_t bytes) const noexcept;
  /// Sets the file's length to `bytes` (ftruncate, retrying EINTR) or throws ScratchError naming
  /// the path and the length.
  void truncate(std::uint64_t bytes) const;

 private:
  int descriptor_ = -1;
  int registry_slot_ = -1;
  std::filesystem::path path_;
  FaultInjection faults_;
};

}  // namespace dati::scratch::detail
