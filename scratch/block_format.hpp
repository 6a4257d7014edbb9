#pragma once
// Internal to scratch/: the byte layout of a block and its checksum (see docs/scratch.md).
//
//   block (block_bytes, a multiple of 4096):
//     [0, 32)        BlockHeader
//     [32, used)     records, each: RecordHeader (8 bytes) + payload, padded with zeros to 8 bytes
//     [used, end)    unused, not covered by the checksum, contents unspecified
//
// Every record starts 8-byte aligned, so a payload of doubles can be read in place. Records are
// chained backwards (RecordHeader::previous) so that a block can be walked in both directions
// without an index.

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace dati::scratch::detail {

inline constexpr std::uint32_t kBlockMagic = 0x49544144u;  // "DATI" read as little-endian bytes

struct BlockHeader {
  std::uint32_t magic = kBlockMagic;
  std::uint32_t record_count = 0;  ///< records in this block (>= 1 for a written block)
  std::uint32_t used_bytes = 0;    ///< header + records, a multiple of 8; the checksum covers [0, used)
  std::uint32_t last_record = 0;   ///< offset of the last RecordHeader; 0 = none
  std::uint64_t block_index = 0;   ///< position of the block in the store (detects misplaced blocks)
  std::uint64_t checksum = 0;      ///< block_checksum over [0, used) with this field taken as zero
};
static_assert(sizeof(BlockHeader) == 32);
inline constexpr std::size_t kBlockHeaderBytes = sizeof(BlockHeader);
inline constexpr std::size_t kChecksumOffset = 24;

struct RecordHeader {
  std::uint32_t size = 0;      ///< payload bytes (without padding)
  std::uint32_t previous = 0;  ///< offset of the previous RecordHeader in the block; 0 = first record
};
static_assert(sizeof(RecordHeader) == 8);
inline constexpr std::size_t kRecordHeaderBytes = sizeof(RecordHeader);

constexpr std::size_t padded_to_8(std::size_t bytes) {
  return (bytes + 7) & ~std::size_t{7};
}

inline BlockHeader load_block_header(const std::byte* block) {
  BlockHeader header;
  std::memcpy(&header, block, sizeof header);
  return header;
}
inline void store_block_header(std::byte* block, const BlockHeader& header) {
  std::memcpy(block, &header, sizeof header);
}
inline RecordHeader load_record_header(const std::byte* at) {
  RecordHeader header;
  std::memcpy(&header, at, sizeof header);
  return header;
}

/// A 64-bit hash of bytes [data, data + bytes), bytes a multiple of 8: four independent
/// multiply-rotate lanes over 8-byte words (xxHash64-style structure, not byte-compatible with
/// xxHash), a final avalanche. Several GB/s per core, so it never dominates a solve reading ~1 GB/s.
std::uint64_t hash_words(const std::byte* data, std::size_t bytes, std::uint64_t seed);

/// The checksum of a block whose header says used_bytes: the hash of [0, used) with the checksum
/// field taken as zero. Does not modify the block.
std::uint64_t block_checksum(const std::byte* block, std::uint32_t used_bytes);

}  // namespace dati::scratch::detail
