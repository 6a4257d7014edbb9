#pragma once
// Internal to scratch/: the blocks of a memory-mode store, all held in memory for the store's life.
// Block i is blocks()[i]; blocks kept by RecordStore::clear() are handed out again, in order, before
// any fresh one is taken, so a refill touches no fresh pages. Used from the caller's thread only.
// Memory: huge-page-advised arena regions (block_arena.hpp), released with the object.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "scratch/block_arena.hpp"

namespace dati::scratch::detail {

class MemoryBlocks {
 public:
  explicit MemoryBlocks(std::size_t block_bytes) : block_bytes_(block_bytes), arena_(block_bytes, 0) {}

  /// The memory of block `index`, which is at most the number of blocks provided so far: a kept
  /// block, or a fresh one (std::bad_alloc if mmap fails).
  std::byte* provide(std::uint64_t index) {
    if (index == blocks_.size()) blocks_.push_back(arena_.allocate());
    return blocks_[index];
  }
  std::byte* block(std::uint64_t index) const { return blocks_[index]; }
  /// Capacity hint: the blocks beyond those held, up to `blocks`, come from one pre-faulted mapping
  /// (BlockArena::reserve). Nothing for blocks already held.
  void reserve(std::uint64_t blocks) {
    if (blocks <= blocks_.size()) return;
    arena_.reserve(static_cast<std::size_t>(blocks - blocks_.size()));
    blocks_.reserve(static_cast<std::size_t>(blocks));
  }
  std::uint64_t memory_bytes() const { return static_cast<std::uint64_t>(arena_.allocated()) * block_bytes_; }

 private:
  std::size_t block_bytes_;
  BlockArena arena_;
  std::vector<std::byte*> blocks_;  ///< every block taken; those at or past the store's count are kept
};

}  // namespace dati::scratch::detail
