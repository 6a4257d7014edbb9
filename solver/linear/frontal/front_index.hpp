#pragma once
// The front index: which front slot holds a DOF. Open addressing with linear probing (key -1 =
// empty) and backward-shift deletion, sized for the front (capacity >= 2 x entries), so its memory
// follows the front's width, not the track's length. Key and slot share one entry, so a probe
// touches one cache line. Not thread-safe; no allocation except when it grows past 2 x entries.

#include <cstddef>
#include <vector>

#include "model/conventions.hpp"

namespace dati::solver::frontal {

class FrontIndex {
 public:
  /// Empties the index, with room for `expected` entries before it grows.
  void reset(std::size_t expected) {
    std::size_t capacity = 16;
    while (capacity < 2 * expected) capacity *= 2;
    entries_.assign(capacity, Entry{});
    mask_ = capacity - 1;
    size_ = 0;
  }
  /// The slot of dof, or -1 when absent.
  int find(DofIndex dof) const {
    const Entry* const entries = entries_.data();
    for (std::size_t i = home(dof);; i = (i + 1) & mask_) {
      if (entries[i].key == dof) return entries[i].slot;
      if (entries[i].key < 0) return -1;
    }
  }
  /// dof must be absent.
  void insert(DofIndex dof, int slot) {
    if (2 * (size_ + 1) > entries_.size()) grow();
    std::size_t i = home(dof);
    while (entries_[i].key >= 0) i = (i + 1) & mask_;
    entries_[i] = Entry{dof, slot};
    ++size_;
  }
  /// dof must be present.
  void erase(DofIndex dof) {
    Entry* const entries = entries_.data();
    std::size_t i = home(dof);
    while (entries[i].key != dof) i = (i + 1) & mask_;
    // Backward shift: move later entries of the probe run into the hole when their home allows.
    for (std::size_t j = (i + 1) & mask_;; j = (j + 1) & mask_) {
      if (entries[j].key < 0) break;
      const std::size_t h = home(entries[j].key);
      const bool movable = i <= j ? (h <= i || h > j) : (h <= i && h > j);
      if (movable) {
        entries[i] = entries[j];
        i = j;
      }
    }
    entries[i] = Entry{};
    --size_;
  }
  /// Entries held.
  std::size_t size() const { return size_; }

 private:
  struct Entry {
    DofIndex key = -1;
    int slot = -1;
  };
  // Identity hashing: the DOFs of a front lie in a narrow window of consecutive numbers (track order),
  // which then never collide; scattered DOFs still work, with longer probe runs.
  std::size_t home(DofIndex dof) const { return static_cast<std::size_t>(dof) & mask_; }
  void grow() {
    std::vector<Entry> old;
    old.swap(entries_);
    reset(old.size());  // doubles the capacity
    for (const Entry& entry : old) {
      if (entry.key >= 0) insert(entry.key, entry.slot);
    }
  }
  std::vector<Entry> entries_;
  std::size_t mask_ = 0;
  std::size_t size_ = 0;
};

}  // namespace dati::solver::frontal
