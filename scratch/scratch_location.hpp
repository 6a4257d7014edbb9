#pragma once
// Where scratch files go. A scratch file holds data that does not fit the memory budget, so it
// must be on a disk: a directory on tmpfs or ramfs (statfs f_type TMPFS_MAGIC / RAMFS_MAGIC) is
// memory, and a scratch file there would take the memory the budget was meant to spare.
//
//   requested directory given   used as is if it exists and is not tmpfs/ramfs; a tmpfs/ramfs one
//                               is refused (ScratchError naming the fix).
//   none requested              the system temp directory (TMPDIR, else /tmp). When it is on
//                               tmpfs/ramfs (the default on many distributions), `fallback`
//                               (/var/tmp, the conventional place for large temporary files) is
//                               used instead, provided it is a writable directory on a disk, and
//                               the result carries a one-line note saying so; otherwise
//                               ScratchError naming the fix.
// scratch/ prints nothing: the caller decides where the note goes.

#include <filesystem>
#include <string>

namespace dati::scratch {

/// The disk directory used when the system temp directory is on tmpfs/ramfs.
inline constexpr const char* kDiskTemporaryDirectory = "/var/tmp";

struct ScratchLocation {
  std::filesystem::path path;  ///< the directory scratch files are created in
  /// Empty, or one line (no trailing newline): the system temp directory was on tmpfs/ramfs and
  /// `path` is used instead; names the key that chooses the directory (solver.scratch_dir).
  std::string note;
};

/// Resolves the scratch directory as described above. Throws ScratchError (record_store.hpp) when
/// `requested` (or, none given, the system temp directory) cannot be examined (statfs fails, e.g.
/// missing), when `requested` is on tmpfs/ramfs, and when the system temp directory is on
/// tmpfs/ramfs and `fallback` is missing, not a directory, on tmpfs/ramfs too, or not writable
/// (access W_OK|X_OK). A requested directory is not checked for writability here: creating the
/// scratch file reports that. Every message names the directory and a fix that exists.
ScratchLocation resolve_scratch_directory(const std::filesystem::path& requested,
                                          const std::filesystem::path& fallback = kDiskTemporaryDirectory);

}  // namespace dati::scratch
