#pragma once
// The window index of a frontal factor (docs/solvers.md "Windowed solves"), built by factorize next
// to the records and read by the windowed solve. Per chunk (record): its RecordLocation and its first
// group (16 bytes). Per group (consecutive batches of one chunk, closed once they hold >= kGroupPivots
// pivots, and at the chunk's end): the byte offset of its first batch, the range of its pivot DOFs
// and of every DOF its batches reference (20 bytes), and two running bounds (max pivot DOF over the
// groups up to it, min over the groups from it: 8 bytes). At most 28/64 = 0.44 bytes per DOF, plus
// 44 bytes per chunk. Elimination follows the track, so a window's groups are consecutive and found
// by binary search over the running bounds.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "model/conventions.hpp"
#include "scratch/record_store.hpp"

namespace dati::solver::frontal {

/// Pivots per group of the window index.
constexpr std::size_t kGroupPivots = 64;

class WindowIndex {
 public:
  struct Chunk {
    std::uint64_t block;  ///< the record's RecordLocation
    std::uint32_t offset;
    std::uint32_t first_group;  ///< index of its first group
  };
  struct Group {
    std::uint32_t offset;    ///< byte offset of its first batch in the chunk
    std::int32_t pivot_low;  ///< smallest and largest DOF eliminated by its batches
    std::int32_t pivot_high;
    std::int32_t reference_low;  ///< smallest and largest DOF any of its batches references
    std::int32_t reference_high;
  };

  // Building (factorize): clear(), then per record begin_chunk() and add_batch() per batch written
  // to it, in record order, then finish().

  /// Drops the index; capacity is kept, so rebuilding it allocates nothing.
  void clear();
  /// A new record at `location`: closes the open group, opens the record's entry.
  void begin_chunk(scratch::RecordLocation location) {
    close_group();
    chunks_.push_back(Chunk{location.block, location.offset, static_cast<std::uint32_t>(groups_.size())});
  }
  /// A batch of m pivots just written to the current record: its offset and DOF ranges.
  void add_batch(const Group& batch, std::size_t m) {
    Group& group = open_group_;
    if (open_group_pivots_ == 0) {
      group = batch;
    } else {
      group.pivot_low = std::min(group.pivot_low, batch.pivot_low);
      group.pivot_high = std::max(group.pivot_high, batch.pivot_high);
      group.reference_low = std::min(group.reference_low, batch.reference_low);
      group.reference_high = std::max(group.reference_high, batch.reference_high);
    }
    open_group_pivots_ += m;
    if (open_group_pivots_ >= kGroupPivots) close_group();
  }
  /// Closes the last group and computes the running bounds.
  void finish();

  // Reading (the windowed solve).

  std::size_t chunk_count() const { return chunks_.size(); }
  std::size_t group_count() const { return groups_.size(); }
  const Chunk& chunk(std::size_t c) const { return chunks_[c]; }
  const Group& group(std::size_t g) const { return groups_[g]; }
  /// The first group whose running maximum pivot DOF reaches `first` (no group before it has a
  /// pivot >= first).
  std::size_t first_group_reaching(DofIndex first) const;
  /// One past the last group whose running minimum pivot DOF (over the groups from it) is below
  /// `high` (no group from it on has a pivot < high).
  std::size_t end_group_below(DofIndex high) const;
  /// The chunk holding group g: the last whose first group is <= g.
  std::size_t chunk_of(std::size_t g) const;
  /// The byte offset where group g (in chunk c, of chunk_bytes bytes) ends.
  std::size_t group_end(std::size_t g, std::size_t c, std::size_t chunk_bytes) const {
    const bool last_of_chunk =
        g + 1 == groups_.size() || (c + 1 < chunks_.size() && chunks_[c + 1].first_group == g + 1);
    return last_of_chunk ? chunk_bytes : std::size_t{groups_[g + 1].offset};
  }
  /// Bytes held (chunk table, groups, running bounds).
  std::uint64_t bytes() const;

 private:
  void close_group() {
    if (open_group_pivots_ == 0) return;
    groups_.push_back(open_group_);
    open_group_pivots_ = 0;
  }

  std::vector<Chunk> chunks_;
  std::vector<Group> groups_;
  std::vector<std::int32_t> running_pivot_high_;  ///< max of pivot_high over groups [0, g]
  std::vector<std::int32_t> running_pivot_low_;   ///< min of pivot_low over groups [g, end)
  Group open_group_{};
  std::size_t open_group_pivots_ = 0;  ///< 0 = no group open
};

}  // namespace dati::solver::frontal
