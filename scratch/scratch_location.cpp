// Where scratch files go: the requested directory, the system temp directory, or /var/tmp when the
// latter is memory (tmpfs/ramfs). See scratch_location.hpp.
#include "scratch/scratch_location.hpp"

#include <linux/magic.h>
#include <sys/statfs.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <system_error>

#include "scratch/scratch_file.hpp"
#include "scratch/store_types.hpp"

namespace dati::scratch {
namespace detail {

FilesystemCheck examine_directory(const std::filesystem::path& directory) {
  struct statfs filesystem {};
  if (::statfs(directory.c_str(), &filesystem) != 0) return FilesystemCheck{errno, nullptr};
  const auto type = static_cast<unsigned long>(filesystem.f_type);
  if (type == static_cast<unsigned long>(TMPFS_MAGIC)) return FilesystemCheck{0, "tmpfs"};
  if (type == static_cast<unsigned long>(RAMFS_MAGIC)) return FilesystemCheck{0, "ramfs"};
  return FilesystemCheck{};
}

std::filesystem::path system_temp_directory() {
  std::error_code error;
  std::filesystem::path directory = std::filesystem::temp_directory_path(error);  // TMPDIR, else /tmp
  if (error) {
    throw ScratchError("scratch: cannot find the system temp directory: " + error.message(), directory, 0,
                       error.value());
  }
  return directory;
}

void throw_unusable_directory(const std::filesystem::path& directory, int error_number) {
  throw ScratchError(
      "scratch: cannot use scratch directory " + directory.string() + ": " + std::strerror(error_number),
      directory, 0, error_number);
}

void throw_memory_directory(const std::filesystem::path& directory, const char* memory) {
  throw ScratchError("scratch: solver.scratch_dir = " + directory.string() + ": a " + memory +
                         " (memory, not disk); choose a directory on a disk, or solver.memory_budget = 0 "
                         "to keep the factor in memory",
                     directory, 0, 0);
}

}  // namespace detail

ScratchLocation resolve_scratch_directory(const std::filesystem::path& requested,
                                          const std::filesystem::path& fallback) {
  if (!requested.empty()) {
    const detail::FilesystemCheck check = detail::examine_directory(requested);
    if (check.error_number != 0) detail::throw_unusable_directory(requested, check.error_number);
    if (check.memory != nullptr) detail::throw_memory_directory(requested, check.memory);
    return ScratchLocation{requested, {}};
  }
  const std::filesystem::path system = detail::system_temp_directory();
  const detail::FilesystemCheck check = detail::examine_directory(system);
  if (check.error_number != 0) detail::throw_unusable_directory(system, check.error_number);
  if (check.memory == nullptr) return ScratchLocation{system, {}};

  std::string named = "the system temp directory " + system.string();
  if (const char* tmpdir = std::getenv("TMPDIR");
      tmpdir != nullptr && std::filesystem::path(tmpdir) == system) {
    named += " (TMPDIR)";
  }
  named += " is a " + std::string(check.memory) + " (memory, not disk)";

  // The fallback must be a writable directory on a disk.
  const detail::FilesystemCheck disk = detail::examine_directory(fallback);
  std::string problem;
  int error_number = 0;
  std::error_code ignored;
  if (disk.error_number != 0) {
    error_number = disk.error_number;
    problem = std::strerror(error_number);
  } else if (!std::filesystem::is_directory(fallback, ignored)) {
    error_number = ENOTDIR;
    problem = "not a directory";
  } else if (disk.memory != nullptr) {
    problem = "a " + std::string(disk.memory) + " too";
  } else if (::access(fallback.c_str(), W_OK | X_OK) != 0) {
    error_number = errno;
    problem = std::string("not writable: ") + std::strerror(error_number);
  }
  if (!problem.empty()) {
    throw ScratchError("scratch: " + named + " and " + fallback.string() + " cannot be used instead (" +
                           problem +
                           "); set solver.scratch_dir to a directory on a disk, or solver.memory_budget = 0 "
                           "to keep the factor in memory",
                       fallback, 0, error_number);
  }
  return ScratchLocation{fallback, named + ", so the scratch file goes to " + fallback.string() +
                                       " instead (solver.scratch_dir chooses the directory)"};
}

}  // namespace dati::scratch
