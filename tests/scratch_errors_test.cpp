// Record store failures: every error names the path, the offset and the system's message, is one
// line, is re-thrown on the caller's thread when it happened on the I/O thread, and leaves no scratch
// file behind. Covers missing/unwritable directories, tmpfs refusal, ENOSPC/EFBIG, short writes and
// reads, checksum corruption, and a store destroyed while an exception unwinds.
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "scratch/record_store.hpp"
#include "testing_support.hpp"

namespace dati::scratch {
namespace {

using test_support::TempDir;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

using Record = std::vector<std::byte>;

/// count records of random sizes in [0, max_bytes] (a few of exactly max_bytes and 0), random bytes.
inline std::vector<Record> random_records(std::size_t count, std::size_t max_bytes, std::uint64_t seed) {
  std::mt19937_64 random(seed);
  std::uniform_int_distribution<std::size_t> size_of(0, max_bytes);
  std::vector<Record> records(count);
  for (std::size_t i = 0; i < count; ++i) {
    const std::size_t size = i % 97 == 5 ? max_bytes : i % 89 == 7 ? 0 : size_of(random);
    records[i].resize(size);
    for (std::byte& b : records[i]) b = static_cast<std::byte>(random() & 0xffu);
  }
  return records;
}

inline bool same_bytes(std::span<const std::byte> got, const Record& expected) {
  return got.size() == expected.size() && std::equal(got.begin(), got.end(), expected.begin());
}

constexpr std::size_t kBlock = 16384;

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

/// Asserts the contract of a ScratchError message: one line, naming what it says it names.
void expect_names(const ScratchError& error, const std::string& path, std::uint64_t offset,
                  int error_number) {
  const std::string what = error.what();
  SCOPED_TRACE(what);
  EXPECT_FALSE(contains(what, "\n")) << "message must be one line";
  EXPECT_EQ(what.rfind("scratch: ", 0), 0u);
  EXPECT_TRUE(contains(what, path)) << "path " << path;
  EXPECT_TRUE(contains(what, "offset " + std::to_string(offset))) << "offset " << offset;
  EXPECT_TRUE(contains(what, std::strerror(error_number)))
      << "system message " << std::strerror(error_number);
  EXPECT_EQ(error.offset(), offset);
  EXPECT_EQ(error.error_number(), error_number);
  EXPECT_EQ(error.path().string(), path);
}

StoreOptions file_options(const TempDir& dir, std::uint64_t buffers) {
  StoreOptions options;
  options.directory = dir.path();
  options.block_bytes = kBlock;
  options.memory_budget = buffers * kBlock;
  return options;
}

/// Appends records of 1000 bytes until `blocks` blocks exist, then seals.
void fill_and_seal(RecordStore& store, std::uint64_t blocks) {
  const std::vector<std::byte> record(1000, std::byte{0x3c});
  while (store.block_count() <= blocks) store.append(record.data(), record.size());
  store.seal();
}

void read_all_forward(RecordStore& store) {
  auto cursor = store.read_forward();
  while (cursor.next().data()) {
  }
}

void read_all_backward(RecordStore& store) {
  auto cursor = store.read_backward();
  while (cursor.next().data()) {
  }
}

// One synchronous mode (one buffer) and one with the background I/O thread (four buffers).
class ScratchFailures : public ::testing::TestWithParam<std::uint64_t> {
 protected:
  TempDir dir;
};
std::string buffers_name(const ::testing::TestParamInfo<std::uint64_t>& buffers) {
  return std::to_string(buffers.param) + "_buffers";
}
INSTANTIATE_TEST_SUITE_P(Buffers, ScratchFailures, ::testing::Values(1, 4), buffers_name);

TEST(ScratchDirectoryErrors, MissingDirectory) {
  TempDir dir;
  StoreOptions options;
  options.directory = dir.path() / "does-not-exist";
  options.memory_budget = 1 << 20;
  try {
    RecordStore store(options);
    FAIL() << "a missing directory was accepted";
  } catch (const ScratchError& error) {
    const std::string what = error.what();
    EXPECT_TRUE(contains(what, options.directory.string())) << what;
    EXPECT_TRUE(contains(what, std::strerror(ENOENT))) << what;
    EXPECT_EQ(error.error_number(), ENOENT);
    EXPECT_FALSE(contains(what, "\n"));
  }
  EXPECT_EQ(dir.entries().size(), 0u);
}

TEST(ScratchDirectoryErrors, UnwritableDirectoryUnderARegularFile) {
  // Tests run as root, for whom permissions do not stop a write; a "directory" whose parent is a
  // regular file cannot hold a file for anyone.
  TempDir dir;
  std::ofstream(dir.path() / "plain-file") << "x";
  StoreOptions options;
  options.directory = dir.path() / "plain-file" / "sub";
  options.memory_budget = 1 << 20;
  try {
    RecordStore store(options);
    FAIL() << "a directory under a regular file was accepted";
  } catch (const ScratchError& error) {
    const std::string what = error.what();
    EXPECT_TRUE(contains(what, options.directory.string())) << what;
    EXPECT_TRUE(contains(what, std::strerror(ENOTDIR))) << what;
    EXPECT_EQ(error.error_number(), ENOTDIR);
  }
  // The regular file itself as the directory: statfs works, creating a file in it does not.
  options.directory = dir.path() / "plain-file";
  EXPECT_THAT([&] { RecordStore store(options); },
              ThrowsMessage<ScratchError>(
                  AllOf(HasSubstr(options.directory.string()), HasSubstr(std::strerror(ENOTDIR)))));
  EXPECT_EQ(dir.entries().size(), 1u);  // only plain-file
}

TEST(ScratchDirectoryErrors, ReadOnlyFilesystem) {
  // A read-only mount refuses even root; skip when the platform offers none.
  const char* candidates[] = {"/sys/fs/cgroup", "/sys", "/proc/sys"};
  for (const char* candidate : candidates) {
    struct statvfs info {};
    if (::statvfs(candidate, &info) != 0 || !(info.f_flag & ST_RDONLY)) continue;
    StoreOptions options;
    options.directory = candidate;
    options.memory_budget = 1 << 20;
    options.allow_tmpfs = true;
    EXPECT_THROW(RecordStore store(options), ScratchError) << candidate;
    return;
  }
  GTEST_SKIP() << "no read-only filesystem mounted here";
}

TEST(ScratchDirectoryErrors, TmpfsIsRefusedUnlessAllowed) {
  if (!test_support::on_tmpfs("/dev/shm")) GTEST_SKIP() << "/dev/shm is not tmpfs here";
  StoreOptions options;
  options.directory = "/dev/shm";
  options.memory_budget = 1 << 20;
  options.name = "dati-tmpfs-test-" + std::to_string(::getpid());
  const auto leftovers = [&] {
    std::size_t count = 0;
    for (const auto& entry : std::filesystem::directory_iterator("/dev/shm")) {
      count += entry.path().filename().string().rfind(options.name, 0) == 0;
    }
    return count;
  };
  EXPECT_THAT([&] { RecordStore store(options); },
              ThrowsMessage<ScratchError>(
                  AllOf(HasSubstr("/dev/shm"), HasSubstr("tmpfs"), HasSubstr("memory, not disk"))));
  EXPECT_EQ(leftovers(), 0u);
  options.allow_tmpfs = true;
  {
    RecordStore store(options);
    fill_and_seal(store, 3);
    read_all_forward(store);
    EXPECT_EQ(leftovers(), 1u);
  }
  EXPECT_EQ(leftovers(), 0u);
}

TEST_P(ScratchFailures, InjectedWriteFailureNamesPathOffsetAndErrno) {
  for (const int error_number : {ENOSPC, EFBIG}) {
    StoreOptions options = file_options(dir, GetParam());
    options.faults.fail_write_at_block = 2;
    options.faults.errno_value = error_number;
    std::string path;
    try {
      RecordStore store(options);
      path = store.path().string();
      fill_and_seal(store, 6);  // with the I/O thread, the error surfaces at a later call
      FAIL() << "write failure not reported";
    } catch (const ScratchError& error) {
      expect_names(error, path, 2 * kBlock, error_number);
      EXPECT_TRUE(contains(error.what(), "write of " + std::to_string(kBlock) + " bytes")) << error.what();
    }
    EXPECT_EQ(dir.entries().size(), 0u);
  }
}

TEST_P(ScratchFailures, InjectedShortWrite) {
  StoreOptions options = file_options(dir, GetParam());
  options.faults.short_write_at_block = 1;
  options.faults.errno_value = ENOSPC;
  std::string path;
  try {
    RecordStore store(options);
    path = store.path().string();
    fill_and_seal(store, 5);
    FAIL() << "short write not reported";
  } catch (const ScratchError& error) {
    expect_names(error, path, kBlock, ENOSPC);
    EXPECT_TRUE(contains(error.what(), "short write")) << error.what();
  }
  EXPECT_EQ(dir.entries().size(), 0u);
}

TEST_P(ScratchFailures, RealFileSizeLimitGivesEfbig) {
  // RLIMIT_FSIZE makes the kernel refuse writes past the limit with EFBIG (SIGXFSZ ignored).
  struct rlimit saved {};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &saved), 0);
  const auto previous_handler = ::signal(SIGXFSZ, SIG_IGN);
  struct rlimit limited = saved;
  limited.rlim_cur = 3 * kBlock;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &limited), 0);
  std::string path;
  bool thrown = false;
  try {
    RecordStore store(file_options(dir, GetParam()));
    path = store.path().string();
    fill_and_seal(store, 6);
  } catch (const ScratchError& error) {
    thrown = true;
    expect_names(error, path, 3 * kBlock, EFBIG);
  }
  ::setrlimit(RLIMIT_FSIZE, &saved);
  ::signal(SIGXFSZ, previous_handler);
  EXPECT_TRUE(thrown) << "writing past RLIMIT_FSIZE was not reported";
  EXPECT_EQ(dir.entries().size(), 0u);
}

TEST_P(ScratchFailures, InjectedReadFailureForwardAndBackward) {
  for (const bool forward : {true, false}) {
    StoreOptions options = file_options(dir, GetParam());
    options.faults.fail_read_at_block = 3;
    std::string path;
    try {
      RecordStore store(options);
      path = store.path().string();
      fill_and_seal(store, 12);
      forward ? read_all_forward(store) : read_all_backward(store);
      FAIL() << "read failure not reported";
    } catch (const ScratchError& error) {
      expect_names(error, path, 3 * kBlock, EIO);
      EXPECT_TRUE(contains(error.what(), "read of " + std::to_string(kBlock) + " bytes")) << error.what();
    }
    EXPECT_EQ(dir.entries().size(), 0u);
  }
}

TEST_P(ScratchFailures, InjectedShortRead) {
  StoreOptions options = file_options(dir, GetParam());
  options.faults.short_read_at_block = 2;
  std::string path;
  try {
    RecordStore store(options);
    path = store.path().string();
    fill_and_seal(store, 12);
    read_all_forward(store);
    FAIL() << "short read not reported";
  } catch (const ScratchError& error) {
    expect_names(error, path, 2 * kBlock, EIO);
    EXPECT_TRUE(contains(error.what(), "short read")) << error.what();
  }
  EXPECT_EQ(dir.entries().size(), 0u);
}

TEST_P(ScratchFailures, TruncatedFileGivesShortRead) {
  std::string path;
  try {
    RecordStore store(file_options(dir, GetParam()));
    path = store.path().string();
    fill_and_seal(store, 12);
    // Cut the file in the middle of block 5 (blocks 0..4 stay whole).
    ASSERT_EQ(::truncate(path.c_str(), static_cast<off_t>(5 * kBlock + kBlock / 2)), 0);
    read_all_forward(store);
    FAIL() << "truncated file not reported";
  } catch (const ScratchError& error) {
    expect_names(error, path, 5 * kBlock, EIO);
    EXPECT_TRUE(contains(error.what(), "short read")) << error.what();
  }
  EXPECT_EQ(dir.entries().size(), 0u);
}

TEST_P(ScratchFailures, FlippedByteInTheFileGivesChecksumMismatch) {
  for (const bool by_location : {false, true}) {
    std::string path;
    try {
      RecordStore store(file_options(dir, GetParam()));
      path = store.path().string();
      fill_and_seal(store, 12);
      // Flip one payload byte of block 1 behind the store's back (block 1 is not among the
      // buffers still held after seal, which are the last ones).
      const int fd = ::open(path.c_str(), O_RDWR | O_CLOEXEC);
      ASSERT_GE(fd, 0);
      const off_t victim = static_cast<off_t>(kBlock + 500);
      unsigned char byte = 0;
      ASSERT_EQ(::pread(fd, &byte, 1, victim), 1);
      byte ^= 0x01u;
      ASSERT_EQ(::pwrite(fd, &byte, 1, victim), 1);
      ::close(fd);
      if (by_location) {
        store.read_at(RecordLocation{1, 40});
      } else {
        read_all_backward(store);
      }
      FAIL() << "corruption not detected";
    } catch (const ScratchError& error) {
      expect_names(error, path, kBlock, EIO);
      EXPECT_TRUE(contains(error.what(), "checksum mismatch in block 1 at offset " + std::to_string(kBlock)))
          << error.what();
    }
    EXPECT_EQ(dir.entries().size(), 0u);
  }
}

TEST_P(ScratchFailures, InjectedCorruptionAndTheStoreStaysFailed) {
  StoreOptions options = file_options(dir, GetParam());
  options.faults.corrupt_block = 4;
  RecordStore store(options);
  const std::string path = store.path().string();
  fill_and_seal(store, 12);
  try {
    read_all_forward(store);
    FAIL() << "corruption not detected";
  } catch (const ScratchError& error) {
    expect_names(error, path, 4 * kBlock, EIO);
    EXPECT_TRUE(contains(error.what(), "checksum mismatch in block 4")) << error.what();
  }
  // A failed store stays failed: the next read reports the same error, never stale data, and
  // clearing it for reuse reports it too.
  try {
    read_all_backward(store);
    FAIL() << "a failed store kept reading";
  } catch (const ScratchError& error) {
    EXPECT_TRUE(contains(error.what(), "checksum mismatch in block 4")) << error.what();
  }
  try {
    store.clear();
    FAIL() << "a failed store was cleared for reuse";
  } catch (const ScratchError& error) {
    EXPECT_TRUE(contains(error.what(), "checksum mismatch in block 4")) << error.what();
  }
}

TEST_P(ScratchFailures, ClearedAndRefilledStoreStillVerifiesChecksums) {
  std::string path;
  try {
    RecordStore store(file_options(dir, GetParam()));
    path = store.path().string();
    fill_and_seal(store, 12);
    read_all_forward(store);
    store.clear();  // the refill overwrites the same file in place
    fill_and_seal(store, 10);
    const int fd = ::open(path.c_str(), O_RDWR | O_CLOEXEC);
    ASSERT_GE(fd, 0);
    const off_t victim = static_cast<off_t>(2 * kBlock + 700);  // block 2: not held after seal
    unsigned char byte = 0;
    ASSERT_EQ(::pread(fd, &byte, 1, victim), 1);
    byte ^= 0x10u;
    ASSERT_EQ(::pwrite(fd, &byte, 1, victim), 1);
    ::close(fd);
    read_all_backward(store);
    FAIL() << "corruption of a refilled block not detected";
  } catch (const ScratchError& error) {
    expect_names(error, path, 2 * kBlock, EIO);
    EXPECT_TRUE(contains(error.what(), "checksum mismatch in block 2")) << error.what();
  }
  EXPECT_EQ(dir.entries().size(), 0u);
}

TEST_P(ScratchFailures, StoreDestroyedDuringAnExceptionLeavesNoFile) {
  std::string path;
  try {
    RecordStore store(file_options(dir, GetParam()));
    path = store.path().string();
    const std::vector<std::byte> record(3000, std::byte{1});
    for (int i = 0; i < 40; ++i) store.append(record.data(), record.size());
    EXPECT_TRUE(std::filesystem::exists(path));
    throw std::runtime_error("solver failed half way");
  } catch (const std::runtime_error& error) {
    EXPECT_STREQ(error.what(), "solver failed half way");
  }
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_EQ(dir.entries().size(), 0u);
}

}  // namespace
}  // namespace dati::scratch
