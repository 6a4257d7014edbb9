#include "solver/frontal_solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <system_error>
#include <type_traits>

namespace dati::solver {
namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

constexpr std::size_t round_up_8(std::size_t bytes) {
  return (bytes + 7) & ~std::size_t{7};
}

/// Bytes of the header and DOF list of a batch of m pivots with r DOFs remaining.
constexpr std::size_t batch_index_bytes(std::size_t m, std::size_t r) {
  return round_up_8(4 * (1 + m + r));
}
/// Doubles of a batch: per pivot j, 1 inverse pivot + (m + r - 1 - j) L entries.
constexpr std::size_t batch_value_count(std::size_t m, std::size_t r) {
  return m * (m + r) - m * (m - 1) / 2;
}
constexpr std::size_t batch_bytes(std::size_t m, std::size_t r) {
  return batch_index_bytes(m, r) + sizeof(double) * batch_value_count(m, r);
}
/// Offset (in doubles) of pivot j's column inside a batch's values, front f = m + r.
constexpr std::size_t column_offset(std::size_t j, std::size_t f) {
  return j * f - j * (j - 1) / 2;
}

constexpr std::size_t kMaxFront = std::numeric_limits<std::uint16_t>::max();
/// Pivots per group of the window index (frontal_solver.hpp, "Windowed solves").
constexpr std::size_t kGroupPivots = 64;

/// Splits the elimination of m pivots (r DOFs remaining after all of them) into batches that fit a
/// record of `capacity` bytes: on_batch(first, count, remaining) for consecutive pivot groups.
template <class OnBatch>
void plan_batches(std::size_t m, std::size_t r, std::size_t capacity, OnBatch&& on_batch) {
  std::size_t done = 0;
  while (done < m) {
    std::size_t count = m - done;
    while (count > 1 && batch_bytes(count, m - done - count + r) > capacity) count = (count + 1) / 2;
    const std::size_t remaining = m - done - count + r;
    if (batch_bytes(count, remaining) > capacity) {
      throw std::length_error("FrontalSolver: one pivot with a front of " + std::to_string(1 + remaining) +
                              " DOFs needs " + std::to_string(batch_bytes(1, remaining)) +
                              " bytes, more than a record of " + std::to_string(capacity) +
                              " bytes; raise block_bytes");
    }
    on_batch(done, count, remaining);
    done += count;
  }
}

/// DOF -> front slot, open addressing with linear probing (key -1 = empty), backward-shift
/// deletion. Sized for the front (capacity >= 2 x entries), so its memory does not grow with the track.
/// Key and slot share one entry, so a probe touches one cache line.
class FrontIndex {
 public:
  void reset(std::size_t expected) {
    std::size_t capacity = 16;
    while (capacity < 2 * expected) capacity *= 2;
    entries_.assign(capacity, Entry{});
    mask_ = capacity - 1;
    size_ = 0;
  }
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

void validate_element(const StreamElement& element, DofIndex n) {
  if (element.size < 0) {
    throw std::invalid_argument("stream element " + std::to_string(element.ordinal) + " has size " +
                                std::to_string(element.size));
  }
  for (int a = 0; a < element.size; ++a) {
    const DofIndex dof = element.dofs[a];
    if (dof < 0 || dof >= n) {
      throw std::invalid_argument("stream element " + std::to_string(element.ordinal) + " names DOF " +
                                  std::to_string(dof) + ", outside [0, " + std::to_string(n) + ")");
    }
    for (int b = 0; b < a; ++b) {
      if (element.dofs[b] == dof) {
        throw std::invalid_argument("stream element " + std::to_string(element.ordinal) + " names DOF " +
                                    std::to_string(dof) + " twice");
      }
    }
  }
}

std::size_t bit_bytes(int size) {
  return (static_cast<std::size_t>(size) + 7) / 8;
}

/// Folds an element's structure (size and DOFs) into a fingerprint of the stream's structure
/// (rotate-xor per DOF, one multiply per element: cheap enough for the factorization's hot loop).
std::uint64_t fold_structure(std::uint64_t hash, const StreamElement& element) {
  hash ^= static_cast<std::uint64_t>(element.size);
  for (int p = 0; p < element.size; ++p) {
    hash = ((hash << 7) | (hash >> 57)) ^ static_cast<std::uint64_t>(element.dofs[p]);
  }
  return hash * 0x100000001b3ull;
}
constexpr std::uint64_t kFingerprintSeed = 0xcbf29ce484222325ull;

/// Accumulates batch sizes into chunks exactly as factorize() fills records.
struct ChunkPlan {
  std::size_t capacity = 0;
  std::size_t used = 0;
  std::size_t batches_in_chunk = 0;
  std::uint64_t total_bytes = 0;
  std::uint64_t chunks = 0;
  std::uint64_t batches = 0;
  std::size_t max_batches_per_chunk = 0;
  std::vector<std::uint32_t> sizes;  ///< bytes of each chunk
  void add(std::size_t bytes) {
    if (used + bytes > capacity) finish();
    used += bytes;
    ++batches_in_chunk;
    ++batches;
  }
  void finish() {
    if (used == 0) return;
    total_bytes += used;
    sizes.push_back(static_cast<std::uint32_t>(used));
    ++chunks;
    max_batches_per_chunk = std::max(max_batches_per_chunk, batches_in_chunk);
    used = 0;
    batches_in_chunk = 0;
  }
};

// ---------------------------------------------------------------------------------------------
// Solve kernels. K > 0: compile-time number of right-hand sides (the loops over them unroll);
// K == 0: k at run time, y in `work`. b is row-major with row stride `stride`.

template <int K>
struct Columns {
  static constexpr Eigen::Index count(Eigen::Index) { return K; }
};
template <>
struct Columns<0> {
  static Eigen::Index count(Eigen::Index k) { return k; }
};

struct BatchView {
  std::size_t m;
  std::size_t f;  ///< m + r
  const std::int32_t* dofs;
  const double* values;
  const std::byte* end;
};

inline BatchView read_batch(const std::byte* at) {
  std::uint16_t counts[2];
  std::memcpy(counts, at, sizeof counts);
  BatchView batch;
  batch.m = counts[0];
  batch.f = std::size_t{counts[0]} + counts[1];
  batch.dofs = reinterpret_cast<const std::int32_t*>(at + 4);
  batch.values = reinterpret_cast<const double*>(at + batch_index_bytes(batch.m, counts[1]));
  batch.end = reinterpret_cast<const std::byte*>(batch.values + batch_value_count(batch.m, counts[1]));
  return batch;
}

/// Row of DOF `dof` in b, whose first row is DOF `base` (0 for a full solve, the window's first DOF
/// for a windowed one).
inline double* row_of(double* b, std::int32_t dof, DofIndex base, Eigen::Index stride) {
  return b + (static_cast<Eigen::Index>(dof) - base) * stride;
}

/// True when dof lies in [low, low + size) (one unsigned compare).
inline bool in_window(std::int32_t dof, DofIndex low, std::uint64_t size) {
  return static_cast<std::uint64_t>(static_cast<std::int64_t>(dof) - low) < size;
}

// The fast kernels: every DOF the bytes reference is a row of b (a full solve, or a group of
// batches inside the window). Forward: L y = b and z = D^-1 y per pivot, in elimination order.
template <int K>
void forward_chunk(std::span<const std::byte> chunk, double* b, Eigen::Index stride, Eigen::Index k,
                   double* work, DofIndex base) {
  const Eigen::Index columns = Columns<K>::count(k);
  const std::byte* at = chunk.data();
  const std::byte* const end = at + chunk.size();
  double fixed[K > 0 ? K : 1];
  double* y = K > 0 ? fixed : work;
  while (at < end) {
    const BatchView batch = read_batch(at);
    const double* v = batch.values;
    for (std::size_t j = 0; j < batch.m; ++j) {
      const double inverse_pivot = *v++;
      double* b_j = row_of(b, batch.dofs[j], base, stride);
      for (Eigen::Index c = 0; c < columns; ++c) y[c] = b_j[c];
      for (std::size_t t = j + 1; t < batch.f; ++t) {
        const double l = *v++;
        double* b_t = row_of(b, batch.dofs[t], base, stride);
        for (Eigen::Index c = 0; c < columns; ++c) b_t[c] -= l * y[c];
      }
      for (Eigen::Index c = 0; c < columns; ++c) b_j[c] = y[c] * inverse_pivot;
    }
    at = batch.end;
  }
}

/// Finds the starts of the batches of `chunk` (headers only) into offsets; returns their number.
inline std::size_t batch_starts(std::span<const std::byte> chunk, std::span<std::uint32_t> offsets) {
  std::size_t batches = 0;
  for (const std::byte* at = chunk.data(); at < chunk.data() + chunk.size(); at = read_batch(at).end) {
    if (batches == offsets.size())
      throw std::logic_error("FrontalSolver: a factor record holds more batches than planned");
    offsets[batches++] = static_cast<std::uint32_t>(at - chunk.data());
  }
  return batches;
}

// Backward: L^T x = z, batches and pivots in reverse elimination order.
template <int K>
void backward_chunk(std::span<const std::byte> chunk, double* b, Eigen::Index stride, Eigen::Index k,
                    double* work, std::span<std::uint32_t> offsets, DofIndex base) {
  const Eigen::Index columns = Columns<K>::count(k);
  // Batches are variable-length: find their starts (headers only), then visit them in reverse.
  std::size_t batches = batch_starts(chunk, offsets);
  double fixed[K > 0 ? K : 1];
  double* x = K > 0 ? fixed : work;
  while (batches > 0) {
    const BatchView batch = read_batch(chunk.data() + offsets[--batches]);
    for (std::size_t j = batch.m; j-- > 0;) {
      const double* l = batch.values + column_offset(j, batch.f) + 1;  // skip the inverse pivot
      double* b_j = row_of(b, batch.dofs[j], base, stride);
      for (Eigen::Index c = 0; c < columns; ++c) x[c] = b_j[c];
      for (std::size_t t = j + 1; t < batch.f; ++t) {
        const double l_tj = *l++;
        const double* b_t = row_of(b, batch.dofs[t], base, stride);
        for (Eigen::Index c = 0; c < columns; ++c) x[c] -= l_tj * b_t[c];
      }
      for (Eigen::Index c = 0; c < columns; ++c) b_j[c] = x[c];
    }
  }
}

// The checked kernels, for batches that reference DOFs outside the window W = [low, low + size)
// (b's first row is DOF low): the same operations as the fast kernels, skipping every pivot whose
// DOF is outside W and every update that reads or writes a DOF outside W (the substitutions of
// L_W D_W L_W^T, L_W the factor's principal submatrix on W).
template <int K>
void forward_checked(std::span<const std::byte> bytes, double* b, Eigen::Index stride, Eigen::Index k,
                     double* work, DofIndex low, std::uint64_t size) {
  const Eigen::Index columns = Columns<K>::count(k);
  const std::byte* at = bytes.data();
  const std::byte* const end = at + bytes.size();
  double fixed[K > 0 ? K : 1];
  double* y = K > 0 ? fixed : work;
  while (at < end) {
    const BatchView batch = read_batch(at);
    const double* v = batch.values;
    for (std::size_t j = 0; j < batch.m; ++j) {
      if (!in_window(batch.dofs[j], low, size)) {
        v += batch.f - j;  // the inverse pivot and the column's f - j - 1 multipliers
        continue;
      }
      const double inverse_pivot = *v++;
      double* b_j = row_of(b, batch.dofs[j], low, stride);
      for (Eigen::Index c = 0; c < columns; ++c) y[c] = b_j[c];
      for (std::size_t t = j + 1; t < batch.f; ++t) {
        const double l = *v++;
        if (!in_window(batch.dofs[t], low, size)) continue;
        double* b_t = row_of(b, batch.dofs[t], low, stride);
        for (Eigen::Index c = 0; c < columns; ++c) b_t[c] -= l * y[c];
      }
      for (Eigen::Index c = 0; c < columns; ++c) b_j[c] = y[c] * inverse_pivot;
    }
    at = batch.end;
  }
}

template <int K>
void backward_checked(std::span<const std::byte> bytes, double* b, Eigen::Index stride, Eigen::Index k,
                      double* work, std::span<std::uint32_t> offsets, DofIndex low, std::uint64_t size) {
  const Eigen::Index columns = Columns<K>::count(k);
  std::size_t batches = batch_starts(bytes, offsets);
  double fixed[K > 0 ? K : 1];
  double* x = K > 0 ? fixed : work;
  while (batches > 0) {
    const BatchView batch = read_batch(bytes.data() + offsets[--batches]);
    for (std::size_t j = batch.m; j-- > 0;) {
      if (!in_window(batch.dofs[j], low, size)) continue;
      const double* l = batch.values + column_offset(j, batch.f) + 1;  // skip the inverse pivot
      double* b_j = row_of(b, batch.dofs[j], low, stride);
      for (Eigen::Index c = 0; c < columns; ++c) x[c] = b_j[c];
      for (std::size_t t = j + 1; t < batch.f; ++t) {
        const double l_tj = *l++;
        if (!in_window(batch.dofs[t], low, size)) continue;
        const double* b_t = row_of(b, batch.dofs[t], low, stride);
        for (Eigen::Index c = 0; c < columns; ++c) x[c] -= l_tj * b_t[c];
      }
      for (Eigen::Index c = 0; c < columns; ++c) b_j[c] = x[c];
    }
  }
}

template <int K>
void solve_passes(scratch::RecordStore& store, double* b, Eigen::Index stride, Eigen::Index k, double* work,
                  std::span<std::uint32_t> offsets) {
  {
    auto cursor = store.read_forward();
    for (auto chunk = cursor.next(); chunk.data() != nullptr; chunk = cursor.next()) {
      forward_chunk<K>(chunk, b, stride, k, work, 0);
    }
  }
  auto cursor = store.read_backward();
  for (auto chunk = cursor.next(); chunk.data() != nullptr; chunk = cursor.next()) {
    backward_chunk<K>(chunk, b, stride, k, work, offsets, 0);
  }
}

/// Calls body(std::integral_constant<int, K>) with K = k for k in 1..8, K = 0 (run time) otherwise.
template <class Body>
void dispatch_columns(Eigen::Index k, Body&& body) {
  switch (k) {
    case 1:
      return body(std::integral_constant<int, 1>{});
    case 2:
      return body(std::integral_constant<int, 2>{});
    case 3:
      return body(std::integral_constant<int, 3>{});
    case 4:
      return body(std::integral_constant<int, 4>{});
    case 5:
      return body(std::integral_constant<int, 5>{});
    case 6:
      return body(std::integral_constant<int, 6>{});
    case 7:
      return body(std::integral_constant<int, 7>{});
    case 8:
      return body(std::integral_constant<int, 8>{});
    default:
      return body(std::integral_constant<int, 0>{});
  }
}

// -----------------------------------------------------------------------------------------------
// Elimination kernel. One pivot (front slot p, its inverse pivot checked and computed): writes the
// multipliers L(rest[t], p) = A(rest[t], p) / d_p, t < later, to v; applies the Schur update
// A(t, u) -= L(t, p) A(u, p) to the later DOFs, each pair once, written to both triangles; clears
// p's row and column (the free-slot invariant). Returns v past the multipliers. Later > 0: the count
// at compile time, so the loops unroll completely for the narrow fronts of a track; Later == 0: the
// count at run time, with `work` (2 * later doubles) for the pivot column and the multipliers.
// `a` is the front (slot-indexed, column-major, leading dimension `capacity`); v and work never
// overlap it.

template <int Later>
double* pivot_kernel(double* __restrict const a, const std::size_t capacity, const std::size_t p,
                     const int* __restrict const rest, const std::size_t later_at_run_time,
                     const double inverse_pivot, double* __restrict const v, double* __restrict const work) {
  constexpr bool kFixed = Later > 0;
  const std::size_t later = kFixed ? static_cast<std::size_t>(Later) : later_at_run_time;
  double fixed_work[kFixed ? 2 * Later : 1];
  double* const w = kFixed ? fixed_work : work;  // A(rest[t], p)
  double* const l = w + later;                   // L(rest[t], p)
  double* const column_p = a + p * capacity;
  for (std::size_t t = 0; t < later; ++t) {
    const double wt = column_p[rest[t]];
    w[t] = wt;
    l[t] = wt * inverse_pivot;
    v[t] = l[t];
  }
  for (std::size_t u = 0; u < later; ++u) {
    const auto slot_u = static_cast<std::size_t>(rest[u]);
    const double w_u = w[u];
    double* const column_u = a + slot_u * capacity;
    for (std::size_t t = u; t < later; ++t) {
      const auto slot_t = static_cast<std::size_t>(rest[t]);
      const double updated = column_u[slot_t] - l[t] * w_u;
      column_u[slot_t] = updated;
      a[slot_u + slot_t * capacity] = updated;
    }
  }
  for (std::size_t t = 0; t < later; ++t) {
    const auto slot_t = static_cast<std::size_t>(rest[t]);
    column_p[slot_t] = 0.0;
    a[p + slot_t * capacity] = 0.0;
  }
  column_p[p] = 0.0;
  return v + later;
}

/// Adds the upper triangle of a size x size element matrix (column-major, symmetric) to both
/// triangles of the front at the element's slots. Size > 0: fixed at compile time (unrolled).
template <int Size>
void assemble_kernel(double* __restrict const a, const std::size_t capacity,
                     const int* __restrict const slots, const double* __restrict const values,
                     const int size_at_run_time) {
  const int size = Size > 0 ? Size : size_at_run_time;
  for (int q = 0; q < size; ++q) {
    const double* const column = values + static_cast<std::ptrdiff_t>(q) * size;
    const auto slot_q = static_cast<std::size_t>(slots[q]);
    double* const front_column = a + slot_q * capacity;
    for (int p = 0; p < q; ++p) {
      const auto slot_p = static_cast<std::size_t>(slots[p]);
      front_column[slot_p] += column[p];
      a[slot_q + slot_p * capacity] += column[p];
    }
    front_column[slot_q] += column[q];
  }
}

inline void assemble_element(double* a, std::size_t capacity, const int* slots, const double* values,
                             int size) {
  switch (size) {
    case 2:
      return assemble_kernel<2>(a, capacity, slots, values, size);
    case 3:
      return assemble_kernel<3>(a, capacity, slots, values, size);
    case 4:
      return assemble_kernel<4>(a, capacity, slots, values, size);
    case 6:
      return assemble_kernel<6>(a, capacity, slots, values, size);
    case 8:
      return assemble_kernel<8>(a, capacity, slots, values, size);
    default:
      return assemble_kernel<0>(a, capacity, slots, values, size);
  }
}

/// pivot_kernel with the count fixed at compile time for later <= 7 (fronts up to 8 wide).
inline double* eliminate_pivot(double* a, std::size_t capacity, std::size_t p, const int* rest,
                               std::size_t later, double inverse_pivot, double* v, double* work) {
  switch (later) {
    case 0:
      a[p + p * capacity] = 0.0;
      return v;
    case 1:
      return pivot_kernel<1>(a, capacity, p, rest, later, inverse_pivot, v, work);
    case 2:
      return pivot_kernel<2>(a, capacity, p, rest, later, inverse_pivot, v, work);
    case 3:
      return pivot_kernel<3>(a, capacity, p, rest, later, inverse_pivot, v, work);
    case 4:
      return pivot_kernel<4>(a, capacity, p, rest, later, inverse_pivot, v, work);
    case 5:
      return pivot_kernel<5>(a, capacity, p, rest, later, inverse_pivot, v, work);
    case 6:
      return pivot_kernel<6>(a, capacity, p, rest, later, inverse_pivot, v, work);
    case 7:
      return pivot_kernel<7>(a, capacity, p, rest, later, inverse_pivot, v, work);
    default:
      return pivot_kernel<0>(a, capacity, p, rest, later, inverse_pivot, v, work);
  }
}

}  // namespace

// -----------------------------------------------------------------------------------------------
// The front: a dense symmetric matrix over `capacity` slots (column-major, both triangles kept equal),
// the DOF of each slot, the active slots in arrival order, the free slots, DOF -> slot.
// Invariant: the row and column of every free slot are zero.
struct FrontalSolver::Front {
  std::size_t capacity = 0;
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

  void reset(std::size_t front_capacity, std::size_t max_element_size) {
    capacity = front_capacity;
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

FrontalSolver::FrontalSolver(FrontalOptions options) : options_(std::move(options)) {
  if (options_.memory_budget == 0) return;
  if (!options_.scratch_dir.empty()) {
    scratch_location_.path = options_.scratch_dir;  // checked by the store when it is created
  } else if (!options_.allow_tmpfs) {
    scratch_location_ = scratch::resolve_scratch_directory({});
  } else {
    std::error_code error;  // a failure is the store's to report
    scratch_location_.path = std::filesystem::temp_directory_path(error);
  }
}
FrontalSolver::~FrontalSolver() = default;

std::filesystem::path FrontalSolver::scratch_path() const {
  return store_ != nullptr ? store_->path() : std::filesystem::path{};
}

std::uint64_t FrontalSolver::store_memory_bytes() const {
  return store_ != nullptr ? store_->statistics().memory_bytes : 0;
}

void FrontalSolver::analyze(const MatrixStream& matrix) {
  const auto start = std::chrono::steady_clock::now();
  analyzed_ = false;
  factorized_ = false;
  store_.reset();
  n_ = matrix.dof_count();
  if (n_ < 0 || n_ > std::numeric_limits<std::int32_t>::max()) {
    throw std::length_error("FrontalSolver: " + std::to_string(n_) +
                            " DOFs; the factor records index DOFs with int32 (at most 2^31 - 1)");
  }
  {  // The record size: a probe store in memory mode (the layout is the same in both modes).
    scratch::StoreOptions probe;
    probe.block_bytes = options_.block_bytes;
    probe.memory_budget = 0;
    chunk_capacity_ = scratch::RecordStore(probe).max_record_bytes();
  }

  // Last appearances, one window of DOFs per pass: last[d - low] = 1 + bit index of DOF d's last
  // appearance in the element bit array (0 = not seen).
  const DofIndex window =
      options_.memory_budget == 0
          ? std::max<DofIndex>(n_, 1)
          : std::max<DofIndex>(1, static_cast<DofIndex>(options_.analysis_memory_bytes / 8));
  std::vector<std::uint64_t> last;
  missing_dof_ = -1;
  bool first_pass = true;
  const DofIndex n = n_;
  std::size_t max_element_size = 0;
  for (DofIndex low = 0; first_pass || low < n_; low += window) {
    const DofIndex high = std::min(n_, low + window);
    last.assign(static_cast<std::size_t>(high - low), 0);
    std::uint64_t bit = 0;
    std::int64_t elements = 0;
    std::uint64_t fingerprint = kFingerprintSeed;
    matrix.for_each([&](const StreamElement& element) {
      if (first_pass) {
        validate_element(element, n);
        max_element_size = std::max(max_element_size, static_cast<std::size_t>(element.size));
      }
      fingerprint = fold_structure(fingerprint, element);
      for (int p = 0; p < element.size; ++p) {
        const DofIndex dof = element.dofs[p];
        if (dof >= low && dof < high)
          last[static_cast<std::size_t>(dof - low)] = bit + static_cast<std::uint64_t>(p) + 1;
      }
      bit += 8 * bit_bytes(element.size);
      ++elements;
    });
    if (first_pass) {
      last_bits_.assign(static_cast<std::size_t>(bit / 8), 0);
      element_count_ = elements;
      structure_fingerprint_ = fingerprint;
    } else if (fingerprint != structure_fingerprint_) {
      throw std::logic_error("FrontalSolver: the element stream changed between two passes of analyze");
    }
    for (DofIndex dof = low; dof < high; ++dof) {
      const std::uint64_t code = last[static_cast<std::size_t>(dof - low)];
      if (code == 0) {
        if (missing_dof_ < 0) missing_dof_ = dof;
      } else {
        last_bits_[static_cast<std::size_t>((code - 1) / 8)] |=
            static_cast<std::uint8_t>(1u << ((code - 1) % 8));
      }
    }
    first_pass = false;
  }
  std::vector<std::uint64_t>().swap(last);

  // Front simulation: width and exact record bytes, packed into chunks as factorize() will.
  FrontIndex index;
  index.reset(64);
  std::size_t front = 0;
  std::size_t max_front = 0;
  ChunkPlan plan;
  plan.capacity = chunk_capacity_;
  std::size_t bits_at = 0;
  matrix.for_each([&](const StreamElement& element) {
    for (int p = 0; p < element.size; ++p) {
      if (index.find(element.dofs[p]) < 0) {
        index.insert(element.dofs[p], 0);
        ++front;
      }
    }
    max_front = std::max(max_front, front);
    if (max_front > kMaxFront) {
      throw std::length_error("FrontalSolver: the front reaches " + std::to_string(max_front) +
                              " DOFs at stream element " + std::to_string(element.ordinal) + ", more than " +
                              std::to_string(kMaxFront));
    }
    std::size_t pivots = 0;
    for (int p = 0; p < element.size; ++p) {
      if ((last_bits_[bits_at + static_cast<std::size_t>(p) / 8] >> (p % 8)) & 1u) {
        index.erase(element.dofs[p]);
        ++pivots;
      }
    }
    bits_at += bit_bytes(element.size);
    if (pivots > 0) {
      plan_batches(pivots, front - pivots, chunk_capacity_,
                   [&](std::size_t, std::size_t count, std::size_t remaining) {
                     plan.add(batch_bytes(count, remaining));
                   });
      front -= pivots;
    }
  });
  plan.finish();

  predicted_chunks_ = plan.chunks;
  predicted_batches_ = plan.batches;
  max_batches_per_chunk_ = plan.max_batches_per_chunk;
  chunk_sizes_ = std::move(plan.sizes);
  statistics_ = SolverStatistics{};
  statistics_.name = "frontal";
  statistics_.dofs = n_;
  statistics_.max_front = static_cast<std::int64_t>(max_front);
  statistics_.predicted_factor_bytes = plan.total_bytes;
  statistics_.analyze_seconds = seconds_since(start);
  front_ = std::make_unique<Front>();
  front_->capacity = max_front;
  max_element_size_ = max_element_size;
  batch_offsets_.assign(std::max<std::size_t>(max_batches_per_chunk_, 1), 0);
  analyzed_ = true;
}

void FrontalSolver::finish_chunk() {
  Front& f = *front_;
  if (f.chunk == nullptr) return;
  if (f.chunk_used != f.chunk_size) {
    throw std::logic_error("FrontalSolver: a factor record came out at " + std::to_string(f.chunk_used) +
                           " bytes instead of the planned " + std::to_string(f.chunk_size) +
                           " (the stream changed since analyze)");
  }
  statistics_.factor_bytes += f.chunk_used;
  f.chunk = nullptr;
}

void FrontalSolver::index_batch(const WindowGroup& batch, std::size_t m) {
  WindowGroup& group = open_group_;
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

void FrontalSolver::close_group() {
  if (open_group_pivots_ == 0) return;
  window_groups_.push_back(open_group_);
  open_group_pivots_ = 0;
}

void FrontalSolver::finish_index() {
  close_group();
  const std::size_t groups = window_groups_.size();
  running_pivot_high_.resize(groups);
  running_pivot_low_.resize(groups);
  std::int32_t high = -1;
  for (std::size_t g = 0; g < groups; ++g) {
    high = std::max(high, window_groups_[g].pivot_high);
    running_pivot_high_[g] = high;
  }
  std::int32_t low = std::numeric_limits<std::int32_t>::max();
  for (std::size_t g = groups; g-- > 0;) {
    low = std::min(low, window_groups_[g].pivot_low);
    running_pivot_low_[g] = low;
  }
}

std::uint64_t FrontalSolver::window_index_bytes() const {
  return window_chunks_.size() * sizeof(WindowChunk) + window_groups_.size() * sizeof(WindowGroup) +
         (running_pivot_high_.size() + running_pivot_low_.size()) * sizeof(std::int32_t);
}

std::byte* FrontalSolver::chunk_space(std::size_t bytes) {
  Front& f = *front_;
  if (f.chunk == nullptr || f.chunk_used + bytes > chunk_capacity_) {
    finish_chunk();
    if (f.next_chunk == chunk_sizes_.size()) {
      throw std::logic_error(
          "FrontalSolver: more factor records than planned (the stream changed since analyze)");
    }
    const std::span<std::byte> record = store_->reserve(chunk_sizes_[f.next_chunk++]);
    close_group();
    const scratch::RecordLocation location = store_->last_location();
    window_chunks_.push_back(
        WindowChunk{location.block, location.offset, static_cast<std::uint32_t>(window_groups_.size())});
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

void FrontalSolver::eliminate_after_element(const MatrixStream& matrix, const StreamElement& element,
                                            const std::uint8_t* bits) {
  Front& f = *front_;
  const int size = element.size;
  const std::size_t capacity = f.capacity;
  double* __restrict const a = f.matrix.data();  // a[row + column * capacity]
  int* const slots = f.element_slots.data();
  int* const order = f.order.data();  // the fully summed slots (element DOF order), then the rest
  int* const active = f.active.data();
  std::uint8_t* const is_pivot = f.is_pivot.data();
  DofIndex* const dof_of_slot = f.dof_of_slot.data();
  // Enter the element's new DOFs into free slots; collect its fully summed DOFs, in its DOF order.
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
    if ((bits[p >> 3] >> (p & 7)) & 1u) {
      order[m++] = slot;
      is_pivot[slot] = 1;
    }
  }
  assemble_element(a, capacity, slots, element.values, size);
  if (m == 0) return;
  // The rest of the front, in arrival order (branch-free filter: order has one spare entry).
  std::size_t total = m;
  const std::size_t active_count = f.active_count;
  for (std::size_t i = 0; i < active_count; ++i) {
    const int slot = active[i];
    order[total] = slot;
    total += is_pivot[slot] ^ 1u;
  }
  const std::size_t r = total - m;
  double* const work = f.pivot_column.data();

  plan_batches(m, r, chunk_capacity_, [&](std::size_t first, std::size_t count, std::size_t remaining) {
    const std::size_t bytes = batch_bytes(count, remaining);
    std::byte* out;
    if (f.chunk != nullptr && f.chunk_used + bytes <= f.chunk_size) {  // fits the current record
      out = f.chunk + f.chunk_used;
      f.chunk_used += bytes;
    } else {
      out = chunk_space(bytes);  // the next planned record, or a logic error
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
    index_batch(WindowGroup{static_cast<std::uint32_t>(out - f.chunk), pivot_low, pivot_high, reference_low,
                            reference_high},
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

  // The pivots leave the front; the remaining slots keep their arrival order.
  for (std::size_t j = 0; j < m; ++j) {
    const auto slot = static_cast<std::size_t>(order[j]);
    f.index.erase(dof_of_slot[slot]);
    dof_of_slot[slot] = -1;
    is_pivot[slot] = 0;
    f.free_slots[f.free_count++] = order[j];
  }
  std::copy(order + m, order + total, active);
  f.active_count = r;
}

void FrontalSolver::factorize(const MatrixStream& matrix) {
  if (!analyzed_ || matrix.dof_count() != n_) analyze(matrix);
  factorized_ = false;
  const auto start = std::chrono::steady_clock::now();
  statistics_.factor_bytes = 0;
  statistics_.scratch_bytes_written = 0;
  statistics_.scratch_bytes_read = 0;
  statistics_.window_solves = 0;
  statistics_.lowest_dof_solved = -1;
  statistics_.highest_dof_solved = -1;
  statistics_.factor_records_read = 0;
  window_chunks_.clear();  // capacity kept: a refactorization allocates nothing here
  window_groups_.clear();
  running_pivot_high_.clear();
  running_pivot_low_.clear();
  open_group_pivots_ = 0;
  if (missing_dof_ >= 0) {
    store_.reset();
    throw NonPositivePivot(missing_dof_, 0.0, matrix.describe_dof(missing_dof_) + ", in no stream element");
  }
  scratch::StoreOptions store_options;
  store_options.directory = scratch_location_.path;
  store_options.block_bytes = options_.block_bytes;
  // The budget is a ceiling: buffers for more blocks than the factor has would never be used.
  store_options.memory_budget =
      std::min(options_.memory_budget, std::max<std::uint64_t>(1, predicted_chunks_) *
                                           static_cast<std::uint64_t>(options_.block_bytes));
  store_options.allow_tmpfs = options_.allow_tmpfs;
  store_options.name = "dati-frontal";
  store_options.faults = options_.faults;
  try {
    if (store_ != nullptr) {
      // A refactorization reuses the store's memory (and scratch file): no fresh pages to fault.
      store_->clear();
    } else {
      store_ = std::make_unique<scratch::RecordStore>(store_options);
    }
    store_->reserve_blocks(predicted_chunks_);  // a chunk is one record, so at most one block
    if (store_->max_record_bytes() != chunk_capacity_) {
      throw std::logic_error("FrontalSolver: the record store's record size differs between its modes");
    }
    Front& f = *front_;
    f.reset(f.capacity, max_element_size_);
    std::size_t bits_at = 0;
    std::int64_t elements = 0;
    std::uint64_t fingerprint = kFingerprintSeed;
    matrix.for_each([&](const StreamElement& element) {
      if (elements == element_count_ || bits_at + bit_bytes(element.size) > last_bits_.size()) {
        throw std::logic_error("FrontalSolver: the element stream changed since analyze (element " +
                               std::to_string(element.ordinal) + "); call analyze() again");
      }
      fingerprint = fold_structure(fingerprint, element);
      eliminate_after_element(matrix, element, last_bits_.data() + bits_at);
      bits_at += bit_bytes(element.size);
      ++elements;
    });
    if (elements != element_count_ || fingerprint != structure_fingerprint_ || f.active_count != 0) {
      throw std::logic_error(
          "FrontalSolver: the element stream's structure changed since analyze; call "
          "analyze() again");
    }
    finish_chunk();
    finish_index();
    if (f.next_chunk != chunk_sizes_.size()) {
      throw std::logic_error(
          "FrontalSolver: fewer factor records than planned (the stream changed since analyze)");
    }
    store_->seal();
  } catch (...) {
    store_.reset();  // removes the scratch file
    throw;
  }
  statistics_.factorize_seconds = seconds_since(start);
  statistics_.scratch_bytes_written = store_->statistics().bytes_written;
  factorized_ = true;
}

void FrontalSolver::solve(Eigen::Ref<RhsMatrix> rhs) {
  if (!factorized_) throw std::logic_error("FrontalSolver::solve called before factorize");
  if (rhs.rows() != n_) {
    throw std::invalid_argument("FrontalSolver::solve: right-hand side has " + std::to_string(rhs.rows()) +
                                " rows, the matrix " + std::to_string(n_));
  }
  const auto start = std::chrono::steady_clock::now();
  const Eigen::Index k = rhs.cols();
  if (k > 0 && n_ > 0) {
    double* b = rhs.data();
    const Eigen::Index stride = rhs.outerStride();
    const std::span<std::uint32_t> offsets(batch_offsets_);
    if (k > 8 && solve_work_.size() < static_cast<std::size_t>(k))
      solve_work_.resize(static_cast<std::size_t>(k));
    double* const work = k > 8 ? solve_work_.data() : nullptr;
    dispatch_columns(k, [&](auto columns) {
      solve_passes<decltype(columns)::value>(*store_, b, stride, k, work, offsets);
    });
    statistics_.factor_records_read += 2 * window_chunks_.size();  // each record once per pass
  }
  record_window(statistics_, 0, n_);
  statistics_.solve_seconds += seconds_since(start);
  ++statistics_.solves;
}

// The windowed passes. Groups [g0, g1] are those that may hold a pivot in W: g0 the first whose
// running maximum of pivot DOFs reaches W, g1 the last whose running minimum (over the groups
// after it) lies below W's end. Among them, a group without a pivot in W is skipped unread; one
// whose every referenced DOF lies in W goes through the fast kernels, the others through the
// checked ones. A chunk is read (store.read_at) when the pass reaches its first needed group.
void FrontalSolver::solve_window(Eigen::Ref<RhsMatrix> rhs, DofIndex first) {
  if (!factorized_) throw std::logic_error("FrontalSolver::solve_window called before factorize");
  check_window("FrontalSolver::solve_window", first, rhs.rows(), n_);
  const auto start = std::chrono::steady_clock::now();
  const Eigen::Index k = rhs.cols();
  const DofIndex high = first + static_cast<DofIndex>(rhs.rows());
  const auto size = static_cast<std::uint64_t>(high - first);
  const auto g0 = static_cast<std::size_t>(
      std::lower_bound(running_pivot_high_.begin(), running_pivot_high_.end(), first) -
      running_pivot_high_.begin());
  const auto g_end =
      static_cast<std::size_t>(std::lower_bound(running_pivot_low_.begin(), running_pivot_low_.end(), high) -
                               running_pivot_low_.begin());
  if (k > 0 && size > 0 && g0 < g_end) {
    double* b = rhs.data();
    const Eigen::Index stride = rhs.outerStride();
    const std::span<std::uint32_t> offsets(batch_offsets_);
    if (k > 8 && solve_work_.size() < static_cast<std::size_t>(k))
      solve_work_.resize(static_cast<std::size_t>(k));
    double* const work = k > 8 ? solve_work_.data() : nullptr;
    const std::size_t chunk_count = window_chunks_.size();
    const std::size_t group_count = window_groups_.size();
    // The chunk holding group g: the last whose first group is <= g.
    const auto chunk_of = [&](std::size_t g) {
      std::size_t low = 0;
      std::size_t count = chunk_count;
      while (count > 0) {  // first chunk whose first_group > g
        const std::size_t half = count / 2;
        if (window_chunks_[low + half].first_group <= g) {
          low += half + 1;
          count -= half + 1;
        } else {
          count = half;
        }
      }
      return low - 1;
    };
    const auto group_end = [&](std::size_t g, std::size_t c, std::size_t chunk_bytes) {
      const bool last_of_chunk =
          g + 1 == group_count || (c + 1 < chunk_count && window_chunks_[c + 1].first_group == g + 1);
      return last_of_chunk ? chunk_bytes : std::size_t{window_groups_[g + 1].offset};
    };
    const auto needed = [&](const WindowGroup& group) {
      return group.pivot_high >= first && group.pivot_low < high;
    };
    const auto interior = [&](const WindowGroup& group) {
      return group.reference_low >= first && group.reference_high < high;
    };
    dispatch_columns(k, [&](auto columns) {
      constexpr int K = decltype(columns)::value;
      std::size_t c = chunk_of(g0);
      std::size_t loaded = chunk_count;  // none
      std::span<const std::byte> chunk;
      const auto load = [&](std::size_t wanted) {
        if (loaded == wanted) return;
        const WindowChunk& entry = window_chunks_[wanted];
        chunk = store_->read_at(scratch::RecordLocation{entry.block, entry.offset});
        loaded = wanted;
        ++statistics_.factor_records_read;
      };
      for (std::size_t g = g0; g < g_end; ++g) {
        while (c + 1 < chunk_count && window_chunks_[c + 1].first_group <= g) ++c;
        const WindowGroup& group = window_groups_[g];
        if (!needed(group)) continue;
        load(c);
        const std::span<const std::byte> bytes =
            chunk.subspan(group.offset, group_end(g, c, chunk.size()) - group.offset);
        if (interior(group)) {
          forward_chunk<K>(bytes, b, stride, k, work, first);
        } else {
          forward_checked<K>(bytes, b, stride, k, work, first, size);
        }
      }
      for (std::size_t g = g_end; g-- > g0;) {
        while (window_chunks_[c].first_group > g) --c;
        const WindowGroup& group = window_groups_[g];
        if (!needed(group)) continue;
        load(c);
        const std::span<const std::byte> bytes =
            chunk.subspan(group.offset, group_end(g, c, chunk.size()) - group.offset);
        if (interior(group)) {
          backward_chunk<K>(bytes, b, stride, k, work, offsets, first);
        } else {
          backward_checked<K>(bytes, b, stride, k, work, offsets, first, size);
        }
      }
    });
  }
  record_window(statistics_, first, high);
  statistics_.solve_seconds += seconds_since(start);
  ++statistics_.solves;
  ++statistics_.window_solves;
}

SolverStatistics FrontalSolver::statistics() const {
  SolverStatistics result = statistics_;
  if (store_ != nullptr) {
    result.scratch_bytes_written = store_->statistics().bytes_written;
    result.scratch_bytes_read = store_->statistics().bytes_read;
  }
  return result;
}

}  // namespace dati::solver
