#pragma once
// Internal to scratch/: memory for blocks. Blocks are carved in order out of anonymous mmap regions,
// 2 MiB aligned and advised for transparent huge pages (MADV_HUGEPAGE): on the target VMs a 4 KiB
// page fault on fresh memory costs ~3-10 us, so 1 GB of fresh blocks costs ~0.9 s in faults with
// small pages and ~0.1 s with huge pages. Regions grow geometrically (2 MiB, 4 MiB, ... 64 MiB);
// pages are resident only once touched. Everything is unmapped when the arena is destroyed.

#include <cstddef>
#include <vector>

namespace dati::scratch::detail {

class BlockArena {
 public:
  /// block_bytes: a multiple of 4096. max_blocks: most blocks ever allocated (0 = unbounded); the
  /// regions never reserve more than max_blocks * block_bytes (rounded up to 2 MiB) in total.
  BlockArena(std::size_t block_bytes, std::size_t max_blocks);
  ~BlockArena();
  BlockArena(const BlockArena&) = delete;
  BlockArena& operator=(const BlockArena&) = delete;

  /// A new block of block_bytes, 4096-aligned, valid until the arena is destroyed. Throws
  /// std::bad_alloc if mmap fails or max_blocks would be exceeded.
  std::byte* allocate();
  /// Makes the next `blocks` allocations come from one mapping: if the newest region has fewer
  /// blocks left, maps a region of exactly `blocks` blocks (the rest of the old region, never
  /// touched, stays unused) and pre-faults it with MADV_POPULATE_WRITE where the kernel has it (one
  /// system call instead of a fault per page; advice only, ignored where unsupported). Throws
  /// std::bad_alloc if mmap fails or max_blocks would be exceeded.
  void reserve(std::size_t blocks);
  std::size_t allocated() const { return allocated_; }

 private:
  struct Region {
    void* address;
    std::size_t bytes;
  };
  std::size_t block_bytes_;
  std::size_t max_blocks_;
  std::size_t allocated_ = 0;
  std::size_t left_in_region_ = 0;  ///< blocks still free in the newest region
  std::byte* next_ = nullptr;
  std::size_t next_region_bytes_;
  std::vector<Region> regions_;

  /// Maps a region of `blocks` blocks (2 MiB aligned, huge-page advised) and makes it the newest.
  void map_region(std::size_t blocks);
};

}  // namespace dati::scratch::detail
