#include "solver/linear/frontal/factorizer.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>

#include "solver/linear/frontal/batch_plan.hpp"
#include "solver/linear/frontal/elimination_kernels.hpp"
#include "solver/linear/frontal/factor_format.hpp"
#include "solver/linear/frontal/front_index.hpp"

namespace dati::solver::frontal {

// The front: a dense symmetric matrix over `capacity` slots (column-major, both triangles kept equal),
// the DOF of each slot, the active slots in arrival order, the free slots, DOF -> slot; and the record
// being written. Invariant: the row and column of every free slot are zero.
struct Factorizer::Front {
  std::size_t capacity = 0;
  std::size_t max_element_size = 0;
  std::vector<double> matrix;
  std::vector<DofIndex> dof_of_slot;
  std::vector<int> active;  ///< active slots [0, active_count), arrival order
  std::size_t active_count = 0;
  std::vector<int> free_slots;  ///< stack [0, free_count)
  std::size_t free_count = 0;
  std::vector<std::uint8_t> is_pivot;
  std::vector<int> order;            ///< elimination order of a batch: pivots, then remaining slots
  std::vector<double> pivot_column;  ///< work of the run-time-width kernel: A(., pivot), then L(., pivot)
  std::vector<int> element_slots;
  FrontIndex index;
  // The chunk being filled: a record reserved in the store with its planned size, written in place.
  std::byte* chunk = nullptr;
  std::size_t chunk_size = 0;
  std::size_t chunk_used = 0;  ///< bytes
  std::size_t next_chunk = 0;  ///< index into the planned chunk sizes
  // The run's context.
  std::size_t chunk_capacity = 0;
  const std::vector<std::uint32_t>* chunk_sizes = nullptr;
  scratch::RecordStore* store = nullptr;
  WindowIndex* window_index = nullptr;
  std::uint64_t* factor_bytes = nullptr;

  void reset() {
    matrix.assign(capacity * capacity, 0.0);
    dof_of_slot.assign(capacity, -1);
    active.assign(capacity, -1);
    active_count = 0;
    free_slots.resize(capacity);
    for (std::size_t s = 0; s < capacity; ++s) free_slots[s] = static_cast<int>(capacity - 1 - s);
    free_count = capacity;
    is_pivot.assign(capacity, 0);
    order.resize(capacity + 1);  // +1: the branch-free filter in eliminate_after_element writes one past
    pivot_column.resize(2 * capacity);
    element_slots.resize(max_element_size);
    index.reset(capacity);
    chunk = nullptr;
    chunk_size = 0;
    chunk_used = 0;
    next_chunk = 0;
  }
};

namespace {

using Front = Factorizer::Front;

/// Checks that the current record came out at its planned size and leaves it.
void finish_chunk(Front& f) {
  if (f.chunk == nullptr) return;
  if (f.chunk_used != f.chunk_size) {
    throw std::logic_error("FrontalSolver: a factor record came out at " + std::to_string(f.chunk_used) +
                           " bytes instead of the planned " + std::to_string(f.chunk_size) +
                           " (the stream changed since analyze)");
  }
  *f.factor_bytes += f.chunk_used;
  f.chunk = nullptr;
}

/// Room for `bytes` of the current chunk; starts the next planned chunk (a reserved store record, and
/// its window-index entry) when the batch does not fit the current one.
[[gnu::noinline]] std::byte* chunk_space(Front& f, std::size_t bytes) {
  if (f.chunk == nullptr || f.chunk_used + bytes > f.chunk_capacity) {
    finish_chunk(f);
    if (f.next_chunk == f.chunk_sizes->size()) {
      throw std::logic_error(
          "FrontalSolver: more factor records than planned (the stream changed since analyze)");
    }
    const std::span<std::byte> record = f.store->reserve((*f.chunk_sizes)[f.next_chunk++]);
    f.window_index->begin_chunk(f.store->last_location());
    f.chunk = record.data();
    f.chunk_size = record.size();
    f.chunk_used = 0;
  }
  if (f.chunk_used + bytes > f.chunk_size) {
    throw std::logic_error(
        "FrontalSolver: a factor record outgrew its planned size (the stream changed since analyze)");
  }
  std::byte* out = f.chunk + f.chunk_used;
  f.chunk_used += bytes;
  return out;
}

/// Enters the element's new DOFs into free slots (slots[p] = DOF p's slot); collects its fully
/// summed DOFs' slots, in its DOF order, into order[0, m) and marks them in is_pivot. Returns m.
std::size_t enter_element(Front& f, const StreamElement& element, const std::uint8_t* bits) {
  const int size = element.size;
  int* const slots = f.element_slots.data();
  int* const order = f.order.data();
  int* const active = f.active.data();
  std::uint8_t* const is_pivot = f.is_pivot.data();
  DofIndex* const dof_of_slot = f.dof_of_slot.data();
  std::size_t m = 0;
  for (int p = 0; p < size; ++p) {
    const DofIndex dof = element.dofs[p];
    int slot = f.index.find(dof);
    if (slot < 0) {
      if (f.free_count == 0) {
        throw std::logic_error("FrontalSolver: the front outgrew its analysis at stream element " +
                               std::to_string(element.ordinal) + " (the stream changed since analyze)");
      }
      slot = f.free_slots[--f.free_count];
      f.index.insert(dof, slot);
      dof_of_slot[slot] = dof;
      active[f.active_count++] = slot;
    }
    slots[p] = slot;
    if (is_last_appearance(bits, p)) {
      order[m++] = slot;
      is_pivot[slot] = 1;
    }
  }
  return m;
}

/// The pivots order[0, m) leave the front; the remaining slots order[m, total) keep their arrival
/// order.
void retire_pivots(Front& f, std::size_t m, std::size_t total) {
  int* const order = f.order.data();
  DofIndex* const dof_of_slot = f.dof_of_slot.data();
  std::uint8_t* const is_pivot = f.is_pivot.data();
  for (std::size_t j = 0; j < m; ++j) {
    const auto slot = static_cast<std::size_t>(order[j]);
    f.index.erase(dof_of_slot[slot]);
    dof_of_slot[slot] = -1;
    is_pivot[slot] = 0;
    f.free_slots[f.free_count++] = order[j];
  }
  std::copy(order + m, order + total, f.active.data());
  f.active_count = total - m;
}

/// Assembles the element, then eliminates the DOFs whose last appearance it is (bits: its
/// last-appearance bits) into the current record, batch by batch (plan_batches). Kept out of line,
/// called from the stream's callback: inlined there, it crowds out the inlining of eliminate_pivot.
[[gnu::noinline]] void eliminate_after_element(Front& f, const MatrixStream& matrix,
                                               const StreamElement& element, const std::uint8_t* bits) {
  const std::size_t capacity = f.capacity;
  double* __restrict const a = f.matrix.data();  // a[row + column * capacity]
  int* const order = f.order.data();             // the fully summed slots (element DOF order), then the rest
  const DofIndex* const dof_of_slot = f.dof_of_slot.data();
  const std::size_t m = enter_element(f, element, bits);
  assemble_element(a, capacity, f.element_slots.data(), element.values, element.size);
  if (m == 0) return;
  // The rest of the front, in arrival order (branch-free filter: order has one spare entry).
  std::size_t total = m;
  const std::size_t active_count = f.active_count;
  const int* const active = f.active.data();
  const std::uint8_t* const is_pivot = f.is_pivot.data();
  for (std::size_t i = 0; i < active_count; ++i) {
    const int slot = active[i];
    order[total] = slot;
    total += is_pivot[slot] ^ 1u;
  }
  const std::size_t r = total - m;
  double* const work = f.pivot_column.data();

  plan_batches(m, r, f.chunk_capacity, [&](std::size_t first, std::size_t count, std::size_t remaining) {
    const std::size_t bytes = batch_bytes(count, remaining);
    std::byte* out;
    if (f.chunk != nullptr && f.chunk_used + bytes <= f.chunk_size) {  // fits the current record
      out = f.chunk + f.chunk_used;
      f.chunk_used += bytes;
    } else {
      out = chunk_space(f, bytes);  // the next planned record, or a logic error
    }
    const std::uint16_t counts[2] = {static_cast<std::uint16_t>(count),
                                     static_cast<std::uint16_t>(remaining)};
    std::memcpy(out, counts, sizeof counts);
    auto* const dofs = reinterpret_cast<std::int32_t*>(out + 4);
    // The DOF list, and its ranges for the window index (scalar loops: indexed loads).
    std::int32_t pivot_low = std::numeric_limits<std::int32_t>::max();
    std::int32_t pivot_high = -1;
    for (std::size_t t = first; t < first + count; ++t) {
      const auto dof = static_cast<std::int32_t>(dof_of_slot[order[t]]);
      dofs[t - first] = dof;
      pivot_low = std::min(pivot_low, dof);
      pivot_high = std::max(pivot_high, dof);
    }
    std::int32_t reference_low = pivot_low;
    std::int32_t reference_high = pivot_high;
    for (std::size_t t = first + count; t < total; ++t) {
      const auto dof = static_cast<std::int32_t>(dof_of_slot[order[t]]);
      dofs[t - first] = dof;
      reference_low = std::min(reference_low, dof);
      reference_high = std::max(reference_high, dof);
    }
    if ((1 + count + remaining) % 2 != 0) dofs[total - first] = 0;  // padding
    f.window_index->add_batch(WindowIndex::Group{static_cast<std::uint32_t>(out - f.chunk), pivot_low,
                                                 pivot_high, reference_low, reference_high},
                              count);
    auto* v = reinterpret_cast<double*>(out + batch_index_bytes(count, remaining));
    for (std::size_t j = first; j < first + count; ++j) {
      const auto p = static_cast<std::size_t>(order[j]);
      const double pivot = a[p + p * capacity];
      if (!(pivot > 0.0) || !std::isfinite(pivot)) {
        const DofIndex dof = dof_of_slot[p];
        throw NonPositivePivot(dof, pivot, matrix.describe_dof(dof), element.ordinal);
      }
      const double inverse_pivot = 1.0 / pivot;
      *v++ = inverse_pivot;
      v = eliminate_pivot(a, capacity, p, order + j + 1, total - j - 1, inverse_pivot, v, work);
    }
  });
  retire_pivots(f, m, total);
}

}  // namespace

Factorizer::Factorizer(std::size_t max_front, std::size_t max_element_size)
    : front_(std::make_unique<Front>()) {
  front_->capacity = max_front;
  front_->max_element_size = max_element_size;
}
Factorizer::~Factorizer() = default;

void Factorizer::run(const MatrixStream& matrix, const FactorPlan& plan, scratch::RecordStore& store,
                     WindowIndex& index, std::uint64_t& factor_bytes) {
  Front& f = *front_;
  f.reset();
  f.chunk_capacity = plan.chunk_capacity;
  f.chunk_sizes = plan.chunk_sizes;
  f.store = &store;
  f.window_index = &index;
  f.factor_bytes = &factor_bytes;
  const LastAppearances& last = *plan.last;
  std::size_t bits_at = 0;
  std::int64_t elements = 0;
  std::uint64_t fingerprint = kFingerprintSeed;
  matrix.for_each([&](const StreamElement& element) {
    if (elements == last.element_count || bits_at + bit_bytes(element.size) > last.bits.size()) {
      throw std::logic_error("FrontalSolver: the element stream changed since analyze (element " +
                             std::to_string(element.ordinal) + "); call analyze() again");
    }
    fingerprint = fold_structure(fingerprint, element);
    eliminate_after_element(f, matrix, element, last.bits.data() + bits_at);
    bits_at += bit_bytes(element.size);
    ++elements;
  });
  if (elements != last.element_count || fingerprint != last.structure_fingerprint || f.active_count != 0) {
    throw std::logic_error(
        "FrontalSolver: the element stream's structure changed since analyze; call "
        "analyze() again");
  }
  finish_chunk(f);
  index.finish();
  if (f.next_chunk != f.chunk_sizes->size()) {
    throw std::logic_error(
        "FrontalSolver: fewer factor records than planned (the stream changed since analyze)");
  }
}

}  // namespace dati::solver::frontal
