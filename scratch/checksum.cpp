// The block checksum: see block_format.hpp for the contract.
#include <bit>

#include "scratch/block_format.hpp"

namespace dati::scratch::detail {
namespace {

// Odd 64-bit constants with well-mixed bits (the primes used by xxHash64).
constexpr std::uint64_t kPrime1 = 0x9E3779B185EBCA87ull;
constexpr std::uint64_t kPrime2 = 0xC2B2AE3D27D4EB4Full;
constexpr std::uint64_t kPrime3 = 0x165667B19E3779F9ull;
constexpr std::uint64_t kPrime4 = 0x85EBCA77C2B2AE63ull;

inline std::uint64_t mix_word(std::uint64_t lane, std::uint64_t word) {
  lane += word * kPrime2;
  lane = std::rotl(lane, 31);
  return lane * kPrime1;
}

inline std::uint64_t load_word(const std::byte* at) {
  std::uint64_t word;
  std::memcpy(&word, at, sizeof word);
  return word;
}

}  // namespace

std::uint64_t hash_words(const std::byte* data, std::size_t bytes, std::uint64_t seed) {
  std::uint64_t lane0 = seed + kPrime1 + kPrime2;
  std::uint64_t lane1 = seed + kPrime2;
  std::uint64_t lane2 = seed;
  std::uint64_t lane3 = seed - kPrime1;
  const std::byte* at = data;
  const std::byte* const stripes_end = data + (bytes & ~std::size_t{31});
  for (; at != stripes_end; at += 32) {  // four independent dependency chains
    lane0 = mix_word(lane0, load_word(at));
    lane1 = mix_word(lane1, load_word(at + 8));
    lane2 = mix_word(lane2, load_word(at + 16));
    lane3 = mix_word(lane3, load_word(at + 24));
  }
  std::uint64_t hash =
      std::rotl(lane0, 1) + std::rotl(lane1, 7) + std::rotl(lane2, 12) + std::rotl(lane3, 18);
  hash = (hash ^ mix_word(0, lane0)) * kPrime1 + kPrime4;
  hash = (hash ^ mix_word(0, lane1)) * kPrime1 + kPrime4;
  hash = (hash ^ mix_word(0, lane2)) * kPrime1 + kPrime4;
  hash = (hash ^ mix_word(0, lane3)) * kPrime1 + kPrime4;
  hash += bytes;
  const std::byte* const end = data + (bytes & ~std::size_t{7});
  for (; at != end; at += 8) hash = std::rotl(hash ^ mix_word(0, load_word(at)), 27) * kPrime1 + kPrime4;
  hash ^= hash >> 33;
  hash *= kPrime2;
  hash ^= hash >> 29;
  hash *= kPrime3;
  hash ^= hash >> 32;
  return hash;
}

std::uint64_t block_checksum(const std::byte* block, std::uint32_t used_bytes) {
  // The header without its checksum field (24 bytes), then the records.
  const std::uint64_t header_hash = hash_words(block, kChecksumOffset, 0);
  return hash_words(block + kBlockHeaderBytes, used_bytes - kBlockHeaderBytes, header_hash);
}

}  // namespace dati::scratch::detail
