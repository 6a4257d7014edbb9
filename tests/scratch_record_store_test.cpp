// Record store round trips: forward, backward and by location, in memory and file modes, bitwise;
// block filling rules; budgets of one and many blocks; I/O statistics; scratch file life cycle.
#include <gtest/gtest.h>
#include <unistd.h>

#include <csignal>

#include <algorithm>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "scratch/record_store.hpp"
#include "testing_support.hpp"

namespace dati::scratch {
namespace {

using test_support::TempDir;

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

constexpr std::size_t kBlock = 16384;  // small blocks: many blocks from little data, fast tests

struct Mode {
  const char* name;
  std::uint64_t memory_budget;  // 0 = memory mode
};
// Memory mode; file mode with one buffer (synchronous), with four buffers (background thread,
// fewer buffers than blocks), and with more buffers than blocks. A budget below one block still
// gets one buffer.
const Mode kModes[] = {{"memory", 0},
                       {"file_below_one_block", 100},
                       {"file_one_block", kBlock},
                       {"file_four_blocks", 4 * kBlock + kBlock / 2},
                       {"file_many_blocks", 1024 * kBlock}};

class ScratchRoundTrip : public ::testing::TestWithParam<Mode> {
 protected:
  StoreOptions options() const {
    StoreOptions o;
    o.directory = dir.path();
    o.block_bytes = kBlock;
    o.memory_budget = GetParam().memory_budget;
    return o;
  }
  bool file_mode() const { return GetParam().memory_budget > 0; }
  TempDir dir;
};

std::string mode_name(const ::testing::TestParamInfo<Mode>& mode) {
  return mode.param.name;
}
INSTANTIATE_TEST_SUITE_P(Modes, ScratchRoundTrip, ::testing::ValuesIn(kModes), mode_name);

TEST_P(ScratchRoundTrip, ForwardBackwardAndByLocationAreBitwiseIdentical) {
  {
    RecordStore store(options());
    const std::vector<Record> records = random_records(2000, store.max_record_bytes(), 42);
    std::vector<RecordLocation> locations;
    for (const Record& r : records) locations.push_back(store.append(r.data(), r.size()));
    store.seal();
    ASSERT_EQ(store.record_count(), records.size());
    ASSERT_GT(store.block_count(), 20u);  // enough blocks to cycle every buffer pool several times
    EXPECT_EQ(file_mode(), !store.path().empty());
    if (file_mode()) {
      EXPECT_TRUE(std::filesystem::exists(store.path()));
      EXPECT_EQ(store.path().parent_path(), dir.path());
      EXPECT_EQ(store.path().filename().string().rfind("dati-", 0), 0u);
    }

    for (int pass = 0; pass < 2; ++pass) {  // a store can be read any number of times
      auto forward = store.read_forward();
      for (std::size_t i = 0; i < records.size(); ++i) {
        const auto got = forward.next();
        ASSERT_NE(got.data(), nullptr) << "record " << i;
        ASSERT_TRUE(same_bytes(got, records[i])) << "forward record " << i << " pass " << pass;
        ASSERT_EQ(reinterpret_cast<std::uintptr_t>(got.data()) % 8, 0u)
            << "record " << i << " not 8-byte aligned";
      }
      EXPECT_EQ(forward.next().data(), nullptr);
      EXPECT_EQ(forward.next().data(), nullptr);  // stays at the end

      auto backward = store.read_backward();
      for (std::size_t i = records.size(); i-- > 0;) {
        const auto got = backward.next();
        ASSERT_NE(got.data(), nullptr) << "record " << i;
        ASSERT_TRUE(same_bytes(got, records[i])) << "backward record " << i << " pass " << pass;
      }
      EXPECT_EQ(backward.next().data(), nullptr);
      EXPECT_EQ(backward.next().data(), nullptr);
    }

    std::vector<std::size_t> order(records.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::shuffle(order.begin(), order.end(), std::mt19937_64(7));
    for (const std::size_t i : order) {
      ASSERT_TRUE(same_bytes(store.read_at(locations[i]), records[i])) << "read_at record " << i;
    }
  }
  EXPECT_EQ(dir.entries().size(), 0u) << "the scratch file must be removed by the destructor";
}

TEST_P(ScratchRoundTrip, ReadAtInsideAForwardScanKeepsTheCursorValid) {
  RecordStore store(options());
  const std::vector<Record> records = random_records(600, 3000, 3);
  std::vector<RecordLocation> locations;
  for (const Record& r : records) locations.push_back(store.append(r.data(), r.size()));
  store.seal();
  auto forward = store.read_forward();
  for (std::size_t i = 0; i < records.size(); ++i) {
    ASSERT_TRUE(same_bytes(forward.next(), records[i])) << "record " << i;
    const std::size_t other = (i * 7919) % records.size();  // a block far away, most of the time
    ASSERT_TRUE(same_bytes(store.read_at(locations[other]), records[other])) << "read_at " << other;
  }
  EXPECT_EQ(forward.next().data(), nullptr);
}

TEST_P(ScratchRoundTrip, ReserveFillsRecordsInPlace) {
  RecordStore store(options());
  const std::vector<Record> records = random_records(300, 5000, 11);
  std::vector<RecordLocation> locations;
  for (const Record& r : records) {
    const std::span<std::byte> space = store.reserve(r.size());
    ASSERT_EQ(space.size(), r.size());
    ASSERT_EQ(reinterpret_cast<std::uintptr_t>(space.data()) % 8, 0u);
    if (!r.empty()) std::memcpy(space.data(), r.data(), r.size());
    locations.push_back(store.last_location());
  }
  store.seal();
  for (std::size_t i = 0; i < records.size(); ++i) {
    ASSERT_TRUE(same_bytes(store.read_at(locations[i]), records[i])) << "record " << i;
  }
}

TEST_P(ScratchRoundTrip, RecordsExactlyFillingABlockAndTheLargestRecord) {
  RecordStore store(options());
  // Block layout: a 32-byte block header, then per record an 8-byte record header and the payload
  // padded to 8 bytes. Two records of (kBlock - 32) / 2 - 8 bytes fill a block exactly.
  const std::size_t half = (kBlock - 32) / 2 - 8;
  ASSERT_EQ(store.max_record_bytes(), kBlock - 32 - 8);
  std::vector<Record> records;
  for (int i = 0; i < 6; ++i) records.push_back(Record(half, static_cast<std::byte>(i)));
  for (int i = 0; i < 3; ++i)
    records.push_back(Record(store.max_record_bytes(), static_cast<std::byte>(100 + i)));
  std::vector<RecordLocation> locations;
  for (const Record& r : records) locations.push_back(store.append(r.data(), r.size()));
  store.seal();
  EXPECT_EQ(store.block_count(), 3u + 3u);  // three exactly full pairs, then one largest record per block
  for (std::size_t i = 0; i < records.size(); ++i) {
    EXPECT_EQ(locations[i].block, i < 6 ? i / 2 : i - 3) << "record " << i;
    EXPECT_TRUE(same_bytes(store.read_at(locations[i]), records[i])) << "record " << i;
  }
  auto backward = store.read_backward();
  for (std::size_t i = records.size(); i-- > 0;) EXPECT_TRUE(same_bytes(backward.next(), records[i]));
}

TEST_P(ScratchRoundTrip, StatisticsCountTheBlocksMoved) {
  RecordStore store(options());
  const std::vector<Record> records = random_records(1500, 2500, 5);
  std::uint64_t payload = 0;
  for (const Record& r : records) {
    store.append(r.data(), r.size());
    payload += r.size();
  }
  store.seal();
  const std::uint64_t blocks = store.block_count();
  StoreStatistics s = store.statistics();
  EXPECT_EQ(s.records, records.size());
  EXPECT_EQ(s.blocks, blocks);
  EXPECT_EQ(s.payload_bytes, payload);
  if (!file_mode()) {
    EXPECT_EQ(s.bytes_written, 0u);
    EXPECT_EQ(s.bytes_read, 0u);
    return;
  }
  // Every block is written once, whole. After seal the buffers hold the last `held` blocks, so a
  // backward pass reads only the others, and leaves the first `held` blocks for a forward pass.
  const std::uint64_t buffers = std::max<std::uint64_t>(1, GetParam().memory_budget / kBlock);
  const std::uint64_t held = std::min(buffers, blocks);
  EXPECT_EQ(s.bytes_written, blocks * kBlock);
  EXPECT_EQ(s.bytes_read, 0u);
  auto backward = store.read_backward();
  while (backward.next().data()) {
  }
  EXPECT_EQ(store.statistics().bytes_read, (blocks - held) * kBlock);
  auto forward = store.read_forward();
  while (forward.next().data()) {
  }
  EXPECT_EQ(store.statistics().bytes_read, 2 * (blocks - held) * kBlock);
  EXPECT_EQ(store.statistics().bytes_written, blocks * kBlock);
}

TEST_P(ScratchRoundTrip, EmptyStoreAndEmptyRecords) {
  {
    RecordStore store(options());
    store.seal();
    EXPECT_EQ(store.block_count(), 0u);
    EXPECT_EQ(store.read_forward().next().data(), nullptr);
    EXPECT_EQ(store.read_backward().next().data(), nullptr);
    EXPECT_EQ(store.statistics().bytes_written, 0u);
  }
  RecordStore store(options());
  const RecordLocation first = store.append(nullptr, 0);
  store.append("abc", 3);
  store.append(nullptr, 0);
  store.seal();
  auto forward = store.read_forward();
  const auto empty = forward.next();
  EXPECT_NE(empty.data(), nullptr);  // an empty record is not the end
  EXPECT_EQ(empty.size(), 0u);
  EXPECT_EQ(forward.next().size(), 3u);
  EXPECT_EQ(forward.next().size(), 0u);
  EXPECT_EQ(forward.next().data(), nullptr);
  EXPECT_EQ(store.read_at(first).size(), 0u);
}

TEST_P(ScratchRoundTrip, MisuseIsALogicError) {
  RecordStore store(options());
  store.append("x", 1);
  EXPECT_THROW(store.read_forward(), std::logic_error);
  EXPECT_THROW(store.read_at(RecordLocation{0, 40}), std::logic_error);
  Record too_big(store.max_record_bytes() + 1);
  EXPECT_THROW(store.append(too_big.data(), too_big.size()), std::length_error);
  store.seal();
  EXPECT_TRUE(store.sealed());
  EXPECT_THROW(store.append("y", 1), std::logic_error);
  EXPECT_THROW(store.read_at(RecordLocation{1, 40}), std::out_of_range);
  EXPECT_THROW(store.read_at(RecordLocation{0, 44}), std::out_of_range);
  auto old_cursor = store.read_forward();
  auto new_cursor = store.read_backward();
  EXPECT_THROW(old_cursor.next(), std::logic_error);
  EXPECT_EQ(new_cursor.next().size(), 1u);
}

/// Appends `records`, seals, and checks a forward pass, a backward pass and read_at of every record.
void fill_and_check(RecordStore& store, const std::vector<Record>& records, const std::string& what) {
  SCOPED_TRACE(what);
  std::vector<RecordLocation> locations;
  for (const Record& r : records) locations.push_back(store.append(r.data(), r.size()));
  store.seal();
  ASSERT_EQ(store.record_count(), records.size());
  auto forward = store.read_forward();
  for (std::size_t i = 0; i < records.size(); ++i) {
    ASSERT_TRUE(same_bytes(forward.next(), records[i])) << "forward record " << i;
  }
  EXPECT_EQ(forward.next().data(), nullptr);
  auto backward = store.read_backward();
  for (std::size_t i = records.size(); i-- > 0;) {
    ASSERT_TRUE(same_bytes(backward.next(), records[i])) << "backward record " << i;
  }
  EXPECT_EQ(backward.next().data(), nullptr);
  for (std::size_t i = 0; i < records.size(); ++i) {
    ASSERT_TRUE(same_bytes(store.read_at(locations[i]), records[i])) << "read_at record " << i;
  }
}

TEST_P(ScratchRoundTrip, ClearedStoreRefillsLikeANewStore) {
  RecordStore store(options());
  const std::filesystem::path path = store.path();
  // A large first fill, a smaller refill (the file must shrink), a larger one (it grows again),
  // and a clear in the middle of writing: each reads back exactly as a new store would.
  const std::vector<Record> large = random_records(900, store.max_record_bytes(), 21);
  const std::vector<Record> small = random_records(150, 4000, 22);
  const std::vector<Record> larger = random_records(1200, store.max_record_bytes(), 23);
  fill_and_check(store, large, "first fill");
  const std::uint64_t large_blocks = store.block_count();
  const std::byte* const first_block = store.read_forward().next().data();
  auto stale = store.read_forward();

  store.clear();
  EXPECT_FALSE(store.sealed());
  EXPECT_EQ(store.block_count(), 0u);
  EXPECT_EQ(store.record_count(), 0u);
  EXPECT_EQ(store.statistics().payload_bytes, 0u);
  EXPECT_EQ(store.statistics().bytes_written, 0u);
  EXPECT_EQ(store.statistics().bytes_read, 0u);
  EXPECT_THROW(stale.next(), std::logic_error);          // cursors made before clear() are stale
  EXPECT_THROW(store.read_forward(), std::logic_error);  // not sealed
  EXPECT_EQ(store.path(), path);                         // the same scratch file is reused

  fill_and_check(store, small, "smaller refill");
  // Memory mode keeps its blocks: the refill lands in the memory of the first fill (no fresh pages).
  if (!file_mode()) {
    EXPECT_EQ(store.read_forward().next().data(), first_block);
  }
  const std::uint64_t small_blocks = store.block_count();
  ASSERT_LT(small_blocks, large_blocks);
  if (file_mode()) {
    EXPECT_EQ(store.statistics().bytes_written, small_blocks * kBlock);  // counts restarted
    EXPECT_EQ(std::filesystem::file_size(path), small_blocks * kBlock);  // stale blocks dropped
  }

  store.clear();
  for (int i = 0; i < 300; ++i)
    store.append(large[static_cast<std::size_t>(i)].data(), large[static_cast<std::size_t>(i)].size());
  store.clear();  // before seal(): the half-written fill is dropped
  fill_and_check(store, larger, "larger refill after a clear in mid-fill");
  EXPECT_GT(store.block_count(), large_blocks);
  if (file_mode()) {
    EXPECT_EQ(std::filesystem::file_size(path), store.block_count() * kBlock);
    EXPECT_EQ(dir.entries().size(), 1u);
  }
}

TEST_P(ScratchRoundTrip, ReserveBlocksIsACapacityHintOnly) {
  const std::vector<Record> records = random_records(700, 6000, 31);
  RecordStore plain(options());
  fill_and_check(plain, records, "no reservation");
  // Reserving fewer, exactly as many or more blocks than the fill needs changes nothing readable.
  for (const std::uint64_t reserved : {std::uint64_t{3}, plain.block_count(), 4 * plain.block_count()}) {
    RecordStore store(options());
    store.reserve_blocks(reserved);
    fill_and_check(store, records, "reserved " + std::to_string(reserved) + " blocks");
    EXPECT_EQ(store.block_count(), plain.block_count());
    EXPECT_EQ(store.statistics().bytes_written, plain.statistics().bytes_written);
    store.clear();
    store.reserve_blocks(reserved);  // on a cleared store: the kept blocks count
    fill_and_check(store, records, "refilled after reserving " + std::to_string(reserved) + " blocks");
  }
}

TEST(ScratchOptions, InvalidBlockSizeNamesTheValue) {
  StoreOptions options;
  options.block_bytes = 5000;
  try {
    RecordStore store(options);
    FAIL() << "block_bytes 5000 accepted";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("5000"), std::string::npos) << error.what();
  }
}

TEST(ScratchFileLifeCycle, HonoursTmpdirAndTheRegistry) {
  TempDir dir;
  const char* previous = std::getenv("TMPDIR");
  const std::string saved = previous ? previous : "";
  ::setenv("TMPDIR", dir.path().c_str(), 1);
  {
    StoreOptions options;  // empty directory: the system temp directory, i.e. $TMPDIR
    options.memory_budget = 1 << 22;
    options.name = "honour";
    const std::size_t live_before = live_scratch_file_count();
    RecordStore store(options);
    EXPECT_EQ(store.path().parent_path(), dir.path());
    EXPECT_EQ(store.path().filename().string().rfind("honour-", 0), 0u);
    EXPECT_EQ(live_scratch_file_count(), live_before + 1);
    EXPECT_EQ(dir.entries().size(), 1u);
    remove_all_scratch_files();  // what a SIGINT handler does
    EXPECT_EQ(dir.entries().size(), 0u);
  }
  if (previous) {
    ::setenv("TMPDIR", saved.c_str(), 1);
  } else {
    ::unsetenv("TMPDIR");
  }
}

TEST(ScratchFileLifeCycle, SigtermHandlerRemovesLiveScratchFiles) {
  // The child (forked, no exec, so it shares `dir`) holds two live stores, one synchronous and one
  // with its I/O thread running, and is interrupted; its handler does what io/'s handler does. It
  // exits with 3 only if both files existed when the signal came.
  GTEST_FLAG_SET(death_test_style, "fast");
  TempDir dir;
  EXPECT_EXIT(
      {
        ::signal(SIGTERM, [](int) {
          remove_all_scratch_files();
          ::_exit(3);
        });
        StoreOptions options;
        options.directory = dir.path();
        options.block_bytes = kBlock;
        options.memory_budget = kBlock;
        RecordStore synchronous(options);
        options.memory_budget = 4 * kBlock;
        RecordStore threaded(options);
        const std::vector<Record> records = random_records(100, 4000, 1);
        for (const Record& r : records) {
          synchronous.append(r.data(), r.size());
          threaded.append(r.data(), r.size());
        }
        if (dir.entries().size() != 2) ::_exit(4);
        ::raise(SIGTERM);
        ::_exit(5);
      },
      ::testing::ExitedWithCode(3), "");
  EXPECT_EQ(dir.entries().size(), 0u) << "an interrupted run left scratch files behind";
}

}  // namespace
}  // namespace dati::scratch
