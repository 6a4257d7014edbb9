#include "solver/linear/frontal/substitution.hpp"

#include <span>

#include "solver/linear/frontal/substitution_kernels.hpp"

namespace dati::solver::frontal {
namespace {

/// The run-time-k kernels' work array (k > 8), or nullptr.
double* column_work(SolveWorkspace& workspace, Eigen::Index k) {
  if (k > 8 && workspace.columns.size() < static_cast<std::size_t>(k))
    workspace.columns.resize(static_cast<std::size_t>(k));
  return k > 8 ? workspace.columns.data() : nullptr;
}

template <int K>
void solve_passes(scratch::RecordStore& store, double* b, Eigen::Index stride, Eigen::Index k, double* work,
                  std::uint32_t* starts) {
  {
    auto cursor = store.read_forward();
    for (auto chunk = cursor.next(); chunk.data() != nullptr; chunk = cursor.next()) {
      forward_chunk<K>(chunk, b, stride, k, work, 0, starts);
    }
  }
  auto cursor = store.read_backward();
  for (auto chunk = cursor.next(); chunk.data() != nullptr; chunk = cursor.next()) {
    backward_chunk<K>(chunk, b, stride, k, work, 0, starts);
  }
}

// The windowed passes over the groups [g0, g_end) that may hold a pivot in W = [first, high). A group
// without a pivot in W is skipped unread; one whose every referenced DOF lies in W goes through the
// fast kernels, the others through the checked ones. A chunk is read when a pass reaches its first
// needed group; the chunk where the passes meet is read once.
struct WindowPass {
  scratch::RecordStore& store;
  const WindowIndex& index;
  double* b;
  Eigen::Index stride;
  Eigen::Index k;
  double* work;
  std::uint32_t* starts;  ///< the batch starts the forward pass pushes and the backward pass pops
  DofIndex first;
  DofIndex high;
  std::uint64_t& records_read;
  std::size_t c = 0;       ///< the chunk of the group at hand
  std::size_t loaded = 0;  ///< the chunk in `chunk`; chunk_count() = none
  std::span<const std::byte> chunk;

  std::uint64_t size() const { return static_cast<std::uint64_t>(high - first); }
  bool needed(const WindowIndex::Group& group) const {
    return group.pivot_high >= first && group.pivot_low < high;
  }
  bool interior(const WindowIndex::Group& group) const {
    return group.reference_low >= first && group.reference_high < high;
  }
  /// The bytes of groups [g, last] (all in chunk c), reading chunk c first if it is not the one loaded.
  std::span<const std::byte> bytes_of(std::size_t g, std::size_t last) {
    if (loaded != c) {
      const WindowIndex::Chunk& entry = index.chunk(c);
      chunk = store.read_at(scratch::RecordLocation{entry.block, entry.offset});
      loaded = c;
      ++records_read;
    }
    const std::size_t begin = index.group(g).offset;
    return chunk.subspan(begin, index.group_end(last, c, chunk.size()) - begin);
  }
  /// Group h goes through the fast kernels with its neighbour of chunk c: it is in chunk c, needed
  /// and interior. Consecutive such groups are one call (one span, so one run of batches can carry
  /// its rows across them); forward and backward form the same spans.
  bool joins(std::size_t h) const {
    const std::size_t chunk_count = index.chunk_count();
    const bool in_chunk =
        h >= index.chunk(c).first_group && (c + 1 >= chunk_count || h < index.chunk(c + 1).first_group);
    return in_chunk && needed(index.group(h)) && interior(index.group(h));
  }

  template <int K>
  void forward(std::size_t g0, std::size_t g_end) {
    const std::size_t chunk_count = index.chunk_count();
    for (std::size_t g = g0; g < g_end; ++g) {
      while (c + 1 < chunk_count && index.chunk(c + 1).first_group <= g) ++c;
      const WindowIndex::Group& group = index.group(g);
      if (!needed(group)) continue;
      if (interior(group)) {
        std::size_t last = g;
        while (last + 1 < g_end && joins(last + 1)) ++last;
        forward_chunk<K>(bytes_of(g, last), b, stride, k, work, first, starts);
        g = last;
      } else {
        forward_checked<K>(bytes_of(g, g), b, stride, k, work, first, size(), starts);
      }
    }
  }

  template <int K>
  void backward(std::size_t g0, std::size_t g_end) {
    for (std::size_t g = g_end; g-- > g0;) {
      while (index.chunk(c).first_group > g) --c;
      const WindowIndex::Group& group = index.group(g);
      if (!needed(group)) continue;
      if (interior(group)) {
        std::size_t low = g;
        while (low > g0 && joins(low - 1)) --low;
        backward_chunk<K>(bytes_of(low, g), b, stride, k, work, first, starts);
        g = low;
      } else {
        backward_checked<K>(bytes_of(g, g), b, stride, k, work, first, size(), starts);
      }
    }
  }
};

}  // namespace

void substitute(scratch::RecordStore& store, double* b, Eigen::Index stride, Eigen::Index k,
                SolveWorkspace& workspace) {
  double* const work = column_work(workspace, k);
  std::uint32_t* const starts = workspace.batch_starts.data();
  dispatch_columns(
      k, [&](auto columns) { solve_passes<decltype(columns)::value>(store, b, stride, k, work, starts); });
}

void substitute_window(scratch::RecordStore& store, const WindowIndex& index, double* b, Eigen::Index stride,
                       Eigen::Index k, DofIndex first, DofIndex high, SolveWorkspace& workspace,
                       std::uint64_t& records_read) {
  const std::size_t g0 = index.first_group_reaching(first);
  const std::size_t g_end = index.end_group_below(high);
  if (k <= 0 || high <= first || g0 >= g_end) return;
  double* const work = column_work(workspace, k);
  WindowPass pass{store,
                  index,
                  b,
                  stride,
                  k,
                  work,
                  workspace.batch_starts.data(),
                  first,
                  high,
                  records_read,
                  index.chunk_of(g0),
                  index.chunk_count(),  // none loaded
                  {}};
  dispatch_columns(k, [&](auto columns) {
    constexpr int K = decltype(columns)::value;
    pass.forward<K>(g0, g_end);
    pass.backward<K>(g0, g_end);
  });
}

}  // namespace dati::solver::frontal
