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
//
// No format version is recorded: a scratch file is written and read by one process (the store
// that created it) and unlinked by it, so no block ever meets a reader of another format.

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
  std::uint64_t checksum = 0;      ///< block_checksum: XXH3 of [0, used) without this field; 0 in memory mode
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

/// The checksum of a block whose header says used_bytes (in [32, block_bytes]): XXH3_64bits with
/// seed 0 (xxHash 0.8, libxxhash) of the 24 header bytes before the checksum field followed by the
/// records [32, used), i.e. of [0, used) without [24, 32). Reads the block, never modifies it;
/// allocates nothing; safe to call from any thread on a block no other thread writes.
std::uint64_t block_checksum(const std::byte* block, std::uint32_t used_bytes);

}  // namespace dati::scratch::detail
