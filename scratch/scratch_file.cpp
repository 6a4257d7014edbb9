// Scratch files: creation, pread/pwrite with complete error messages, and the process-wide
// registry of live scratch paths used by remove_all_scratch_files().
#include "scratch/scratch_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <climits>
#include <cstring>
#include <vector>

#include "scratch/scratch_location.hpp"

namespace dati::scratch {

ScratchError::ScratchError(const std::string& what, std::filesystem::path path, std::uint64_t offset,
                           int error_number)
    : std::runtime_error(what), path_(std::move(path)), offset_(offset), errno_(error_number) {}

namespace {

// The registry: the one piece of process-wide state in dati. A fixed table, so that a signal
// handler can walk it without locks or allocation. Slot states: 0 free, 1 being written, 2 live.
// If all slots are taken, a store still works but its file is not removed by
// remove_all_scratch_files() (only by its destructor).
constexpr std::size_t kRegistrySlots = 128;
struct RegistrySlot {
  std::atomic<int> state{0};
  std::array<char, PATH_MAX> path{};
};
static_assert(std::atomic<int>::is_always_lock_free, "the registry must be usable from a signal handler");
std::array<RegistrySlot, kRegistrySlots> g_scratch_registry;

int register_scratch_path(const std::string& path) {
  if (path.size() >= PATH_MAX) return -1;
  for (std::size_t slot = 0; slot < kRegistrySlots; ++slot) {
    int expected = 0;
    if (g_scratch_registry[slot].state.compare_exchange_strong(expected, 1, std::memory_order_acquire)) {
      std::memcpy(g_scratch_registry[slot].path.data(), path.c_str(), path.size() + 1);
      g_scratch_registry[slot].state.store(2, std::memory_order_release);
      return static_cast<int>(slot);
    }
  }
  return -1;
}

void unregister_scratch_path(int slot) {
  if (slot >= 0) g_scratch_registry[static_cast<std::size_t>(slot)].state.store(0, std::memory_order_release);
}

std::string system_message(int error_number) {
  return std::strerror(error_number);
}

}  // namespace

void remove_all_scratch_files() noexcept {
  for (RegistrySlot& slot : g_scratch_registry) {
    if (slot.state.load(std::memory_order_acquire) == 2) ::unlink(slot.path.data());
  }
}

std::size_t live_scratch_file_count() noexcept {
  std::size_t live = 0;
  for (const RegistrySlot& slot : g_scratch_registry) live += slot.state.load(std::memory_order_acquire) == 2;
  return live;
}

namespace detail {

ScratchFile::ScratchFile(const std::filesystem::path& directory, const std::string& name, bool allow_tmpfs,
                         const FaultInjection& faults)
    : faults_(faults) {
  std::filesystem::path dir = directory;
  if (!allow_tmpfs) {
    dir = resolve_scratch_directory(directory).path;
  } else {
    if (dir.empty()) dir = system_temp_directory();
    const FilesystemCheck check = examine_directory(dir);
    if (check.error_number != 0) throw_unusable_directory(dir, check.error_number);
  }
  if (name.empty() || name.find('/') != std::string::npos) {
    throw ScratchError("scratch: invalid scratch file prefix '" + name + "' (must be non-empty, without '/')",
                       dir, 0, EINVAL);
  }
  std::string pattern = (dir / (name + "-XXXXXX")).string();
  std::vector<char> buffer(pattern.begin(), pattern.end());
  buffer.push_back('\0');
  descriptor_ = ::mkostemp(buffer.data(), O_CLOEXEC);  // O_RDWR | O_CREAT | O_EXCL, mode 0600
  if (descriptor_ < 0) {
    const int error_number = errno;
    throw ScratchError("scratch: cannot create a scratch file " + pattern + " in " + dir.string() + ": " +
                           system_message(error_number),
                       dir, 0, error_number);
  }
  path_ = std::filesystem::path(buffer.data());
  registry_slot_ = register_scratch_path(path_.string());
}

ScratchFile::~ScratchFile() {
  if (descriptor_ >= 0) ::close(descriptor_);
  ::unlink(path_.c_str());  // before unregistering, so an interruption in between still removes it
  unregister_scratch_path(registry_slot_);
}

void ScratchFile::write_exactly(const std::byte* data, std::size_t bytes, std::uint64_t offset,
                                std::uint64_t block) const {
  const auto signed_block = static_cast<std::int64_t>(block);
  std::size_t done = 0;
  while (done < bytes) {
    ssize_t written;
    if (signed_block == faults_.fail_write_at_block) {
      written = -1;
      errno = faults_.errno_value;
    } else if (signed_block == faults_.short_write_at_block && done > 0) {
      written = -1;  // the second half of an injected short write fails
      errno = faults_.errno_value;
    } else if (signed_block == faults_.short_write_at_block) {
      written = ::pwrite(descriptor_, data, bytes / 2, static_cast<off_t>(offset));
    } else {
      written = ::pwrite(descriptor_, data + done, bytes - done, static_cast<off_t>(offset + done));
    }
    if (written < 0 && errno == EINTR) continue;
    if (written <= 0) {
      const int error_number = written < 0 ? errno : ENOSPC;  // pwrite returning 0 means no room
      std::string message = "scratch: write of " + std::to_string(bytes) + " bytes at offset " +
                            std::to_string(offset) + " to " + path_.string() + " failed";
      if (done > 0) message += " after " + std::to_string(done) + " bytes (short write)";
      throw ScratchError(message + ": " + system_message(error_number), path_, offset, error_number);
    }
    done += static_cast<std::size_t>(written);
  }
}

void ScratchFile::read_exactly(std::byte* data, std::size_t bytes, std::uint64_t offset,
                               std::uint64_t block) const {
  const auto signed_block = static_cast<std::int64_t>(block);
  std::size_t done = 0;
  while (done < bytes) {
    ssize_t got;
    if (signed_block == faults_.fail_read_at_block) {
      got = -1;
      errno = faults_.errno_value;
    } else if (signed_block == faults_.short_read_at_block) {
      got = done == 0 ? ::pread(descriptor_, data, bytes / 2, static_cast<off_t>(offset)) : 0;
    } else {
      got = ::pread(descriptor_, data + done, bytes - done, static_cast<off_t>(offset + done));
    }
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) {
      const int error_number = errno;
      throw ScratchError("scratch: read of " + std::to_string(bytes) + " bytes at offset " +
                             std::to_string(offset) + " from " + path_.string() +
                             " failed: " + system_message(error_number),
                         path_, offset, error_number);
    }
    if (got == 0) {
      throw ScratchError("scratch: short read of " + std::to_string(bytes) + " bytes at offset " +
                             std::to_string(offset) + " from " + path_.string() + ": end of file after " +
                             std::to_string(done) + " bytes (file truncated?): " + system_message(EIO),
                         path_, offset, EIO);
    }
    done += static_cast<std::size_t>(got);
  }
}

void ScratchFile::advise_will_need(std::uint64_t offset, std::uint64_t bytes) const noexcept {
  ::posix_fadvise(descriptor_, static_cast<off_t>(offset), static_cast<off_t>(bytes), POSIX_FADV_WILLNEED);
}

void ScratchFile::truncate(std::uint64_t bytes) const {
  while (::ftruncate(descriptor_, static_cast<off_t>(bytes)) != 0) {
    if (errno == EINTR) continue;
    const int error_number = errno;
    throw ScratchError("scratch: cannot truncate " + path_.string() + " to " + std::to_string(bytes) +
                           " bytes: " + system_message(error_number),
                       path_, bytes, error_number);
  }
}

}  // namespace detail
}  // namespace dati::scratch
