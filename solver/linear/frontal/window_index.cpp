#include "solver/linear/frontal/window_index.hpp"

#include <limits>

namespace dati::solver::frontal {

void WindowIndex::clear() {
  chunks_.clear();
  groups_.clear();
  running_pivot_high_.clear();
  running_pivot_low_.clear();
  open_group_pivots_ = 0;
}

void WindowIndex::finish() {
  close_group();
  const std::size_t groups = groups_.size();
  running_pivot_high_.resize(groups);
  running_pivot_low_.resize(groups);
  std::int32_t high = -1;
  for (std::size_t g = 0; g < groups; ++g) {
    high = std::max(high, groups_[g].pivot_high);
    running_pivot_high_[g] = high;
  }
  std::int32_t low = std::numeric_limits<std::int32_t>::max();
  for (std::size_t g = groups; g-- > 0;) {
    low = std::min(low, groups_[g].pivot_low);
    running_pivot_low_[g] = low;
  }
}

std::size_t WindowIndex::first_group_reaching(DofIndex first) const {
  return static_cast<std::size_t>(
      std::lower_bound(running_pivot_high_.begin(), running_pivot_high_.end(), first) -
      running_pivot_high_.begin());
}

std::size_t WindowIndex::end_group_below(DofIndex high) const {
  return static_cast<std::size_t>(
      std::lower_bound(running_pivot_low_.begin(), running_pivot_low_.end(), high) -
      running_pivot_low_.begin());
}

std::size_t WindowIndex::chunk_of(std::size_t g) const {
  std::size_t low = 0;
  std::size_t count = chunks_.size();
  while (count > 0) {  // first chunk whose first_group > g
    const std::size_t half = count / 2;
    if (chunks_[low + half].first_group <= g) {
      low += half + 1;
      count -= half + 1;
    } else {
      count = half;
    }
  }
  return low - 1;
}

std::uint64_t WindowIndex::bytes() const {
  return chunks_.size() * sizeof(Chunk) + groups_.size() * sizeof(Group) +
         (running_pivot_high_.size() + running_pivot_low_.size()) * sizeof(std::int32_t);
}

}  // namespace dati::solver::frontal
