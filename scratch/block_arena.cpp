// Block memory from huge-page-advised mmap regions: see block_arena.hpp.
#include "scratch/block_arena.hpp"

#include <sys/mman.h>

#include <algorithm>
#include <cstdint>
#include <new>

namespace dati::scratch::detail {
namespace {
constexpr std::size_t kHugePageBytes = std::size_t{2} << 20;
constexpr std::size_t kLargestRegionBytes = std::size_t{64} << 20;
}  // namespace

BlockArena::BlockArena(std::size_t block_bytes, std::size_t max_blocks)
    : block_bytes_(block_bytes), max_blocks_(max_blocks), next_region_bytes_(kHugePageBytes) {}

BlockArena::~BlockArena() {
  for (const Region& region : regions_) ::munmap(region.address, region.bytes);
}

void BlockArena::map_region(std::size_t blocks) {
  const std::size_t usable = blocks * block_bytes_;
  // Over-map by one huge page to align the start; the whole mapping is unmapped at the end.
  const std::size_t mapped = usable + kHugePageBytes;
  regions_.reserve(regions_.size() + 1);
  void* address = ::mmap(nullptr, mapped, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (address == MAP_FAILED) throw std::bad_alloc();
  regions_.push_back(Region{address, mapped});
  const auto start = (reinterpret_cast<std::uintptr_t>(address) + kHugePageBytes - 1) & ~(kHugePageBytes - 1);
  next_ = reinterpret_cast<std::byte*>(start);
  ::madvise(next_, usable, MADV_HUGEPAGE);  // advice only: without huge pages it still works
  left_in_region_ = blocks;
  next_region_bytes_ = std::min(kLargestRegionBytes, std::max(next_region_bytes_, usable) * 2);
}

std::byte* BlockArena::allocate() {
  if (max_blocks_ != 0 && allocated_ >= max_blocks_) throw std::bad_alloc();
  if (left_in_region_ == 0) {
    std::size_t blocks = std::max<std::size_t>(1, next_region_bytes_ / block_bytes_);
    if (max_blocks_ != 0) blocks = std::min(blocks, max_blocks_ - allocated_);
    map_region(blocks);
  }
  std::byte* block = next_;
  next_ += block_bytes_;
  --left_in_region_;
  ++allocated_;
  return block;
}

void BlockArena::reserve(std::size_t blocks) {
  if (blocks <= left_in_region_) return;
  if (max_blocks_ != 0 && blocks > max_blocks_ - allocated_) throw std::bad_alloc();
  map_region(blocks);
#ifdef MADV_POPULATE_WRITE
  // Fault the whole region in at once (zeroed by the kernel, huge pages where it can); an older
  // kernel answers EINVAL and the pages are faulted on first touch instead.
  ::madvise(next_, blocks * block_bytes_, MADV_POPULATE_WRITE);
#endif
}

}  // namespace dati::scratch::detail
