// The block checksum, XXH3 64-bit (libxxhash): see block_format.hpp for the contract.
#define XXH_STATIC_LINKING_ONLY  // XXH3_state_t on the stack: a checksum allocates nothing
#include <xxhash.h>
#if defined(__x86_64__)
// libxxhash's run-time dispatch: XXH3_64bits_update becomes the SSE2, AVX2 or AVX-512 kernel that
// the CPU supports (same hash, 2-3x the speed of the SSE2 baseline the library is compiled for).
#include <xxh_x86dispatch.h>
#endif

#include "scratch/block_format.hpp"

namespace dati::scratch::detail {

std::uint64_t block_checksum(const std::byte* block, std::uint32_t used_bytes) {
  // XXH3_64bits (seed 0) of the header without its checksum field, then the records: the streaming
  // form gives the one-shot hash of the concatenation without copying the block.
  XXH3_state_t state;
  XXH3_64bits_reset(&state);
  XXH3_64bits_update(&state, block, kChecksumOffset);
  XXH3_64bits_update(&state, block + kBlockHeaderBytes, used_bytes - kBlockHeaderBytes);
  return XXH3_64bits_digest(&state);
}

}  // namespace dati::scratch::detail
