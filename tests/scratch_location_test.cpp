// Where scratch files go (scratch_location.hpp): a requested directory on a disk is used as is, a
// requested tmpfs is refused with a fix that exists, and a system temp directory on tmpfs is
// replaced by /var/tmp (or the given fallback) with a one-line note, or refused with a clear error
// when the fallback is unusable. A store's budget is a ceiling: its buffers never exceed its blocks.
#include <gtest/gtest.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "scratch/record_store.hpp"
#include "scratch/scratch_location.hpp"
#include "testing_support.hpp"

namespace dati::scratch {
namespace {

namespace fs = std::filesystem;

using test_support::on_tmpfs;
using test_support::ScopedEnvironment;
using test_support::TempDir;

constexpr std::size_t kBlock = 16384;

/// /var/tmp as the store's fallback can be used here: a writable directory that is not tmpfs.
bool var_tmp_usable() {
  return !on_tmpfs(kDiskTemporaryDirectory) && ::access(kDiskTemporaryDirectory, W_OK | X_OK) == 0;
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

/// Names of the entries of `directory` that begin with `prefix`.
std::vector<std::string> entries_with_prefix(const fs::path& directory, const std::string& prefix) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(directory)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) == 0) names.push_back(name);
  }
  return names;
}

/// The message of the ScratchError thrown by resolve_scratch_directory(requested, fallback).
std::string resolve_error(const fs::path& requested, const fs::path& fallback) {
  try {
    const ScratchLocation location = resolve_scratch_directory(requested, fallback);
    ADD_FAILURE() << "accepted: " << location.path << " (" << location.note << ")";
  } catch (const ScratchError& error) {
    return error.what();
  }
  return {};
}

/// Every refusal: one line, names the directory, a fix that exists, and no key that does not.
void expect_fix_named(const std::string& what, const std::string& directory) {
  SCOPED_TRACE(what);
  EXPECT_EQ(what.rfind("scratch: ", 0), 0u);
  EXPECT_FALSE(contains(what, "\n"));
  EXPECT_TRUE(contains(what, directory));
  EXPECT_TRUE(contains(what, "memory, not disk"));
  EXPECT_TRUE(contains(what, "solver.memory_budget = 0"));
  EXPECT_FALSE(contains(what, "allow")) << "names an option a user cannot set";
}

TEST(ScratchLocation, DiskDirectoryIsUsedAsIs) {
  TempDir disk;
  if (on_tmpfs(disk.path())) GTEST_SKIP() << "the system temp directory is a tmpfs here";
  const ScratchLocation requested = resolve_scratch_directory(disk.path());
  EXPECT_EQ(requested.path, disk.path());
  EXPECT_EQ(requested.note, "");
  ScopedEnvironment tmpdir("TMPDIR", disk.path().string());
  const ScratchLocation system = resolve_scratch_directory({});
  EXPECT_EQ(system.path, disk.path());
  EXPECT_EQ(system.note, "");
}

TEST(ScratchLocation, MissingRequestedDirectoryIsAnError) {
  TempDir disk;
  const fs::path missing = disk.path() / "no-such-dir";
  try {
    resolve_scratch_directory(missing);
    FAIL() << "a missing directory was accepted";
  } catch (const ScratchError& error) {
    EXPECT_EQ(std::string(error.what()),
              "scratch: cannot use scratch directory " + missing.string() + ": " + std::strerror(ENOENT));
    EXPECT_EQ(error.error_number(), ENOENT);
  }
}

TEST(ScratchLocation, SystemTempDirectoryOnTmpfsFallsBackWithANote) {
  if (!on_tmpfs("/dev/shm")) GTEST_SKIP() << "/dev/shm is not a tmpfs here";
  TempDir disk;
  if (on_tmpfs(disk.path())) GTEST_SKIP() << "the system temp directory is a tmpfs here";
  ScopedEnvironment tmpdir("TMPDIR", "/dev/shm");
  const ScratchLocation location = resolve_scratch_directory({}, disk.path());
  EXPECT_EQ(location.path, disk.path());
  SCOPED_TRACE(location.note);
  EXPECT_FALSE(contains(location.note, "\n"));
  EXPECT_TRUE(contains(location.note, "/dev/shm (TMPDIR) is a tmpfs"));
  EXPECT_TRUE(contains(location.note, "goes to " + disk.path().string() + " instead"));
  EXPECT_TRUE(contains(location.note, "solver.scratch_dir"));

  if (!var_tmp_usable()) GTEST_SKIP() << "/var/tmp is not a writable disk directory here";
  const ScratchLocation by_default = resolve_scratch_directory({});
  EXPECT_EQ(by_default.path, fs::path("/var/tmp"));
  EXPECT_TRUE(contains(by_default.note, "goes to /var/tmp instead"));
}

TEST(ScratchLocation, StoreWithoutDirectoryAvoidsATmpfsTempDirectory) {
  if (!on_tmpfs("/dev/shm")) GTEST_SKIP() << "/dev/shm is not a tmpfs here";
  if (!var_tmp_usable()) GTEST_SKIP() << "/var/tmp is not a writable disk directory here";
  ScopedEnvironment tmpdir("TMPDIR", "/dev/shm");
  StoreOptions options;
  options.block_bytes = kBlock;
  options.memory_budget = 2 * kBlock;
  options.name = "dati-location-test-" + std::to_string(::getpid());
  {
    RecordStore store(options);
    EXPECT_EQ(store.path().parent_path(), fs::path("/var/tmp"));
    const std::vector<std::byte> record(1000, std::byte{0x5c});
    while (store.block_count() < 4) store.append(record.data(), record.size());
    store.seal();
    auto cursor = store.read_backward();
    std::size_t records = 0;
    while (cursor.next().data() != nullptr) ++records;
    EXPECT_EQ(records, store.record_count());
    EXPECT_EQ(entries_with_prefix("/var/tmp", options.name).size(), 1u);
    EXPECT_EQ(entries_with_prefix("/dev/shm", options.name).size(), 0u);
  }
  EXPECT_EQ(entries_with_prefix("/var/tmp", options.name).size(), 0u);
}

TEST(ScratchLocation, RequestedTmpfsIsAnErrorNamingTheFix) {
  if (!on_tmpfs("/dev/shm")) GTEST_SKIP() << "/dev/shm is not a tmpfs here";
  const std::string what = resolve_error("/dev/shm", kDiskTemporaryDirectory);
  expect_fix_named(what, "/dev/shm");
  EXPECT_EQ(what,
            "scratch: solver.scratch_dir = /dev/shm: a tmpfs (memory, not disk); choose a directory on a "
            "disk, or solver.memory_budget = 0 to keep the factor in memory");
  // The store refuses it the same way, and creates nothing.
  StoreOptions options;
  options.directory = "/dev/shm";
  options.memory_budget = kBlock;
  options.name = "dati-location-test-" + std::to_string(::getpid());
  try {
    RecordStore store(options);
    FAIL() << "tmpfs accepted";
  } catch (const ScratchError& error) {
    EXPECT_EQ(std::string(error.what()), what);
  }
  EXPECT_EQ(entries_with_prefix("/dev/shm", options.name).size(), 0u);
}

TEST(ScratchLocation, UnusableFallbackIsAClearError) {
  if (!on_tmpfs("/dev/shm")) GTEST_SKIP() << "/dev/shm is not a tmpfs here";
  TempDir disk;
  const fs::path plain_file = disk.path() / "plain-file";
  std::ofstream(plain_file) << "x";
  ScopedEnvironment tmpdir("TMPDIR", "/dev/shm");
  {
    const fs::path missing = disk.path() / "no-such-dir";
    const std::string what = resolve_error({}, missing);
    expect_fix_named(what, missing.string());
    EXPECT_TRUE(contains(what, "the system temp directory /dev/shm (TMPDIR) is a tmpfs")) << what;
    EXPECT_TRUE(contains(what, "cannot be used instead (" + std::string(std::strerror(ENOENT)) + ")"))
        << what;
    EXPECT_TRUE(contains(what, "set solver.scratch_dir to a directory on a disk")) << what;
  }
  {
    const std::string what = resolve_error({}, plain_file);
    expect_fix_named(what, plain_file.string());
    EXPECT_TRUE(contains(what, "(not a directory)")) << what;
  }
  {
    const std::string what = resolve_error({}, plain_file / "below");  // statfs: ENOTDIR
    expect_fix_named(what, (plain_file / "below").string());
    EXPECT_TRUE(contains(what, std::strerror(ENOTDIR))) << what;
  }
  {
    const std::string what = resolve_error({}, "/dev/shm");
    expect_fix_named(what, "/dev/shm");
    EXPECT_TRUE(contains(what, "(a tmpfs too)")) << what;
  }
  // Not writable: a read-only mount refuses even root; a mode-0500 directory refuses anybody else.
  for (const char* candidate : {"/sys/fs/cgroup", "/sys", "/proc/sys"}) {
    struct statvfs info {};
    if (::statvfs(candidate, &info) != 0 || !(info.f_flag & ST_RDONLY)) continue;
    const std::string what = resolve_error({}, candidate);
    expect_fix_named(what, candidate);
    EXPECT_TRUE(contains(what, "not writable: " + std::string(std::strerror(EROFS)))) << what;
    break;
  }
  if (::geteuid() != 0) {
    const fs::path locked = disk.path() / "locked";
    fs::create_directory(locked);
    fs::permissions(locked, fs::perms::owner_read | fs::perms::owner_exec);
    const std::string what = resolve_error({}, locked);
    fs::permissions(locked, fs::perms::owner_all);
    expect_fix_named(what, locked.string());
    EXPECT_TRUE(contains(what, "not writable: " + std::string(std::strerror(EACCES)))) << what;
  }
}

TEST(ScratchBudget, BudgetAboveTheStoreCostsNoMoreThanItsBlocks) {
  TempDir disk;
  StoreOptions options;
  options.directory = disk.path();
  options.allow_tmpfs = true;  // the test's temp directory may be a tmpfs
  options.block_bytes = kBlock;
  options.memory_budget = std::uint64_t{99999999} << 30;  // 99999999G: far above physical memory
  RecordStore store(options);
  const std::vector<std::byte> record(1000, std::byte{0x7e});
  while (store.block_count() < 6) store.append(record.data(), record.size());
  store.seal();
  for (int pass = 0; pass < 2; ++pass) {
    auto forward = store.read_forward();
    std::size_t records = 0;
    while (forward.next().data() != nullptr) ++records;
    EXPECT_EQ(records, store.record_count());
    auto backward = store.read_backward();
    while (backward.next().data() != nullptr) --records;
    EXPECT_EQ(records, 0u);
  }
  // One buffer per block at most: the whole store stays in its buffers, so nothing is read back.
  EXPECT_EQ(store.statistics().memory_bytes, store.block_count() * kBlock);
  EXPECT_EQ(store.statistics().bytes_written, store.block_count() * kBlock);
  EXPECT_EQ(store.statistics().bytes_read, 0u);
}

}  // namespace
}  // namespace dati::scratch
