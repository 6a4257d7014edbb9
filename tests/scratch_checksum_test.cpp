// The block checksum is XXH3_64bits (xxHash 0.8, seed 0) of the block header without its checksum
// field followed by the records (scratch/block_format.hpp, docs/scratch.md): checked against
// xxHash's published test vectors, against an independent XXH3_64bits of a block read back from a
// live scratch file, and by flipping single bits of a stored block, each of which is reported.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>
#include <xxhash.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "scratch/block_format.hpp"
#include "scratch/record_store.hpp"
#include "testing_support.hpp"

namespace dati::scratch {
namespace {

using test_support::TempDir;

/// xxHash's sanity buffer (tests/sanity_test_vectors.h of xxHash): byte i is the top byte of
/// 2654435761 * 11400714785074694797^i (mod 2^64).
std::vector<unsigned char> sanity_buffer(std::size_t bytes) {
  std::vector<unsigned char> buffer(bytes);
  std::uint64_t generator = 2654435761u;
  for (unsigned char& byte : buffer) {
    byte = static_cast<unsigned char>(generator >> 56);
    generator *= 11400714785074694797ull;
  }
  return buffer;
}

struct Vector {
  std::size_t length;
  std::uint64_t xxh3;  ///< XXH3_64bits, seed 0, of the first `length` bytes of the sanity buffer
};
// Published by xxHash (XSUM_XXH3_testdata, seed 0). Each length is 24 + a multiple of 8, so it fits
// a block: 24 header bytes, then the records.
constexpr std::array<Vector, 7> kPublished{{{32, 0x9feaddbdbf57eed3ull},
                                            {64, 0x9cb48487720ec49dull},
                                            {128, 0xfcff24126754d861ull},
                                            {256, 0x55de574ad89d0ac5ull},
                                            {1024, 0xdd85c9b5c1109c5cull},
                                            {4096, 0xe91206429d1f48f9ull},
                                            {4160, 0x4f323b15321e94e1ull}}};

TEST(ScratchChecksum, IsXxh3OfTheHeaderWithoutItsChecksumThenTheRecords) {
  const std::vector<unsigned char> input = sanity_buffer(4160);
  for (const Vector& vector : kPublished) {
    SCOPED_TRACE("length " + std::to_string(vector.length));
    // The library itself agrees with the published value (and so does this test's buffer).
    EXPECT_EQ(XXH3_64bits(input.data(), vector.length), vector.xxh3);
    // A block whose bytes [0, 24) and [32, used) are the input, with garbage in the checksum field.
    const std::uint32_t used = static_cast<std::uint32_t>(vector.length + 8);
    std::vector<std::byte> block(8192, std::byte{0xee});
    std::memcpy(block.data(), input.data(), detail::kChecksumOffset);
    std::memcpy(block.data() + detail::kBlockHeaderBytes, input.data() + detail::kChecksumOffset,
                vector.length - detail::kChecksumOffset);
    const std::vector<std::byte> before = block;
    EXPECT_EQ(detail::block_checksum(block.data(), used), vector.xxh3);
    EXPECT_EQ(block, before) << "block_checksum modified the block";
  }
}

constexpr std::size_t kBlock = 8192;

/// A sealed one-buffer file-mode store of three blocks of 1000-byte records with varied bytes;
/// block 0 is not held in the buffer after seal, so reading it goes through the file.
void fill(RecordStore& store) {
  std::vector<std::byte> record(1000);
  for (std::uint32_t i = 0; store.block_count() < 3; ++i) {
    for (std::size_t k = 0; k < record.size(); ++k)
      record[k] = static_cast<std::byte>((i * 131 + k * 7) & 0xff);
    store.append(record.data(), record.size());
  }
  store.seal();
}

StoreOptions options_in(const TempDir& dir) {
  StoreOptions options;
  options.directory = dir.path();
  options.allow_tmpfs = true;
  options.block_bytes = kBlock;
  options.memory_budget = kBlock;
  return options;
}

std::vector<std::byte> read_file_block(const std::filesystem::path& path, std::uint64_t block) {
  std::vector<std::byte> bytes(kBlock);
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  EXPECT_GE(fd, 0);
  EXPECT_EQ(::pread(fd, bytes.data(), kBlock, static_cast<off_t>(block * kBlock)),
            static_cast<ssize_t>(kBlock));
  ::close(fd);
  return bytes;
}

TEST(ScratchChecksum, StoredChecksumIsAnIndependentXxh3OfTheFileBlock) {
  TempDir dir;
  RecordStore store(options_in(dir));
  fill(store);
  for (std::uint64_t block = 0; block < store.block_count(); ++block) {
    const std::vector<std::byte> bytes = read_file_block(store.path(), block);
    const detail::BlockHeader header = detail::load_block_header(bytes.data());
    ASSERT_EQ(header.block_index, block);
    ASSERT_GT(header.used_bytes, detail::kBlockHeaderBytes);
    std::vector<std::byte> covered(bytes.begin(), bytes.begin() + detail::kChecksumOffset);
    covered.insert(covered.end(), bytes.begin() + detail::kBlockHeaderBytes,
                   bytes.begin() + header.used_bytes);
    EXPECT_EQ(header.checksum, XXH3_64bits(covered.data(), covered.size())) << "block " << block;
  }
}

TEST(ScratchChecksum, EverySingleFlippedBitOfAStoredBlockIsReported) {
  // Bits in the records (first payload byte, the middle, and, last, the last used byte) and in the
  // stored checksum itself; the other header fields have their own checks (a corrupt header).
  const std::size_t first_payload = detail::kBlockHeaderBytes + detail::kRecordHeaderBytes;
  struct Flip {
    std::size_t byte;
    unsigned bit;
  };
  std::vector<Flip> flips{{first_payload, 0},
                          {first_payload, 7},
                          {kBlock / 3, 3},
                          {detail::kChecksumOffset, 0},
                          {detail::kChecksumOffset + 7, 7}};
  TempDir dir;
  for (std::size_t i = 0; i <= flips.size(); ++i) {
    RecordStore store(options_in(dir));
    fill(store);
    const std::vector<std::byte> bytes = read_file_block(store.path(), 0);
    const detail::BlockHeader header = detail::load_block_header(bytes.data());
    const Flip flip = i < flips.size() ? flips[i] : Flip{header.used_bytes - 1u, 5};
    ASSERT_LT(flip.byte, header.used_bytes);
    SCOPED_TRACE("byte " + std::to_string(flip.byte) + " bit " + std::to_string(flip.bit));
    const int fd = ::open(store.path().c_str(), O_RDWR | O_CLOEXEC);
    ASSERT_GE(fd, 0);
    const auto flipped =
        static_cast<std::byte>(std::to_integer<unsigned>(bytes[flip.byte]) ^ (1u << flip.bit));
    ASSERT_EQ(::pwrite(fd, &flipped, 1, static_cast<off_t>(flip.byte)), 1);
    ::close(fd);
    try {
      store.read_at(RecordLocation{0, static_cast<std::uint32_t>(first_payload)});
      ADD_FAILURE() << "a flipped bit was not reported";
    } catch (const ScratchError& error) {
      EXPECT_NE(std::string(error.what()).find("checksum mismatch in block 0"), std::string::npos)
          << error.what();
      EXPECT_EQ(error.error_number(), EIO);
    }
  }
}

}  // namespace
}  // namespace dati::scratch
