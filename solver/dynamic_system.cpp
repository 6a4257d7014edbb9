#include "solver/dynamic_system.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <utility>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "solver/cpu_clones.hpp"
#include "solver/track_matrix.hpp"

namespace dati::solver {

TrackStepper::TrackStepper(const model::Track& track, LinearSolver& solver, const Newmark& newmark,
                           int load_columns, std::vector<double> initial_displacement)
    : TrackStepper(track, solver, NewmarkIntegrator(newmark), load_columns, std::move(initial_displacement)) {
}

TrackStepper::TrackStepper(const model::Track& track, LinearSolver& solver, const TimeIntegrator& integrator,
                           int load_columns, std::vector<double> initial_displacement)
    : track_(track),
      solver_(solver),
      newmark_(integrator.relations()),
      coefficients_(integrator.coefficients()),
      n_(track.dofs().size()),
      columns_(load_columns) {
  if (load_columns < 0) throw std::invalid_argument("TrackStepper: negative load column count");
  const MatrixCoefficients mass_and_damping[2] = {{0.0, 0.0, 1.0}, {0.0, 1.0, 0.0}};
  operators_ = SymmetricSparse::from_track(track, mass_and_damping);
  const TrackMatrixStream effective(track, 1.0, coefficients_.damping, coefficients_.mass);
  solver_.factorize(effective);
  const auto n = static_cast<std::size_t>(n_);
  if (initial_displacement.empty()) {
    u_.assign(n, 0.0);
  } else if (initial_displacement.size() == n) {
    u_ = std::move(initial_displacement);
  } else {
    throw std::invalid_argument("TrackStepper: initial displacement has " +
                                std::to_string(initial_displacement.size()) + " values, the track " +
                                std::to_string(n) + " DOFs");
  }
  v_.assign(n, 0.0);
  a_.assign(n, 0.0);
  rhs_ = RhsMatrix::Zero(n_, 1 + columns_);
  rows_ = FullRows(operators_);
  // The predictors of the rows a pass's products read: a block of kAdvanceBlock rows updated ahead
  // of the products, 2 bandwidth rows behind it (the products still to do and the rows they read)
  // and bandwidth zero rows after the pass's end: kAdvanceBlock + 4 bandwidth + 2 rows is enough.
  const std::size_t rows = kAdvanceBlock + 4 * static_cast<std::size_t>(operators_.bandwidth()) + 2;
  mass_predictors_.assign(rows, 0.0);
  damping_predictors_.assign(rows, 0.0);
  if (columns_ > 0) superposed_.assign(kAdvanceBlock, 0.0);
  if (rows_.period() > 0) {
    const std::size_t period = rows_.period();
    lane_halo_ = (static_cast<std::size_t>(operators_.bandwidth()) + period - 1) / period;
    lane_mass_.assign(period * (kLaneBays + 2 * lane_halo_), 0.0);
    lane_damping_.assign(lane_mass_.size(), 0.0);
    lane_left_.assign(kLaneBays, 0.0);
    lane_right_.assign(kLaneBays, 0.0);
  }
}

void TrackStepper::prepare() {
  // M (a0 u + a2 v + a3 a) + C (a1 u + a4 v + a5 a), predictors formed on the fly, and the whole
  // right-hand side zeroed in the same pass.
  const double* state[3] = {u_.data(), v_.data(), a_.data()};
  const StepCoefficients& c = coefficients_;
  const double coefficients[6] = {c.m_u, c.m_v, c.m_a, c.c_u, c.c_v, c.c_a};
  const auto stride = static_cast<std::size_t>(1 + columns_);
  operators_.multiply_combination(state, 3, coefficients, rhs_.data(), stride, stride);
}

void TrackStepper::solve() {
  solver_.solve(rhs_);
}

namespace {

/// Everything the fused advance pass reads and writes.
struct AdvanceArguments {
  std::size_t n, columns, bandwidth;
  std::size_t first, end;     ///< the rows of the pass, [first, end) within [0, n)
  double a0, a2, a3, a6, a7;  ///< Newmark's update
  StepCoefficients step;      ///< the next step's predictors (m_u .. c_a)
  // The solution, n x (1 + columns) row-major (u_free | G_1 .. G_columns), and the next right-hand
  // side, same shape: they may be the same buffer. Row r is read by the update of r before the
  // product of r writes it.
  const double* solved;
  double* next;
  const double* column_loads;
  double* superposed;  ///< kAdvanceBlock rows of scratch: a block's superposed displacements (columns > 0)
  double *u, *v, *a;
  const std::uint32_t* row_pattern;  ///< FullRows' row patterns (both triangles of M and C)
  const std::uint32_t* pattern_start;
  const std::int32_t* offsets;
  const double* values;           ///< (M, C) pairs
  const std::uint32_t* diagonal;  ///< each pattern's diagonal entry
  /// The mass and damping predictors of consecutive rows, `capacity` rows each; row r at r - base.
  double *mass, *damping;
  std::size_t capacity;
  // Bay lanes (FullRows::bay_runs): the runs, the period, the halo in bays (ceil(bandwidth /
  // period)), and the buffers: the predictors by row type (period rows of kLaneBays + 2 halo, bay b
  // of the chunk at halo + b) and the two partial sums of one row type (kLaneBays each).
  const FullRows::BayRun *runs, *runs_end;
  std::size_t period, halo;
  double *lane_mass, *lane_damping, *lane_left, *lane_right;
};

/// The Newmark update of `length` rows from their new displacements `solved` (the solution, or its
/// superposition with the load columns) and their next predictors, in one loop the compiler
/// vectorizes (restrict parameters: the arrays do not overlap), each value by Newmark's formulas in
/// a fixed order. Returns false when a new acceleration is not finite.
DATI_CPU_CLONES bool update_rows(const AdvanceArguments& p, std::size_t length,
                                 const double* __restrict solved, double* __restrict u, double* __restrict v,
                                 double* __restrict a, double* __restrict mass, double* __restrict damping) {
  const double a0 = p.a0, a2 = p.a2, a3 = p.a3, a6 = p.a6, a7 = p.a7;
  const StepCoefficients& c = p.step;
  const double m_u = c.m_u, m_v = c.m_v, m_a = c.m_a, c_u = c.c_u, c_v = c.c_v, c_a = c.c_a;
  // Bit 63 set once a new acceleration is inf or NaN: its exponent field, all ones, plus the
  // exponent's lowest bit carries into the sign bit, which no finite exponent reaches (integer
  // operations, so that the loop vectorizes).
  constexpr std::uint64_t kExponent = 0x7ff0000000000000ULL, kExponentUnit = 1ULL << 52;
  std::uint64_t carried = 0;
  for (std::size_t k = 0; k < length; ++k) {
    const double u_new = solved[k];
    const double a_new = a0 * (u_new - u[k]) - a2 * v[k] - a3 * a[k];
    const double v_new = v[k] + a6 * a[k] + a7 * a_new;
    u[k] = u_new;
    v[k] = v_new;
    a[k] = a_new;
    mass[k] = m_u * u_new + m_v * v_new + m_a * a_new;
    damping[k] = c_u * u_new + c_v * v_new + c_a * a_new;
    std::uint64_t bits;
    std::memcpy(&bits, &a_new, sizeof bits);
    carried |= (bits & kExponent) + kExponentUnit;
  }
  return (carried >> 63) == 0;
}

/// How an entry's terms go into the lanes' partial sum.
enum class LaneSum { kAssign, kFromZero, kAdd };  ///< sum = t; sum = 0.0 + t; sum += t

/// One entry's terms in the lanes of a row type: t = m mass[b] + c damping[b] into sum[b] as `kind`
/// says (one loop per kind: the choice is made once per entry, not per lane).
DATI_CPU_CLONES void add_lane_terms(LaneSum kind, std::size_t lanes, double m, double c,
                                    const double* __restrict mass, const double* __restrict damping,
                                    double* __restrict sum) {
  switch (kind) {
    case LaneSum::kAssign:
      for (std::size_t b = 0; b < lanes; ++b) sum[b] = m * mass[b] + c * damping[b];
      return;
    case LaneSum::kFromZero:  // the row-by-row sum's first step, sign of zero and all
      for (std::size_t b = 0; b < lanes; ++b) sum[b] = 0.0 + (m * mass[b] + c * damping[b]);
      return;
    case LaneSum::kAdd:
      for (std::size_t b = 0; b < lanes; ++b) sum[b] += m * mass[b] + c * damping[b];
      return;
  }
}

/// The entries of one row type, as its lanes read them: entry e's terms are
/// m[e] mass[e][b] + c[e] damping[e][b] in lane b; the first `left` entries are the lower
/// triangle's (ascending column), then the diagonal's and the upper triangle's (`right` of them).
struct LaneEntries {
  static constexpr int kSide = 4;  ///< at most this many entries a side go through row_type_sums
  int left, right;                 // (no initializers: filled for each row type, in the pass)
  std::array<const double*, 2 * kSide> mass, damping;
  std::array<double, 2 * kSide> m, c;
};

/// A row type's products in lanes, all its entries in one loop: sum[b * sum_stride] = (0.0 + t_0 +
/// ... + t_{L-1}) + (t_L + ... + t_{L+R-1}), each partial sum in the row-by-row order of
/// row_products (its first left term from 0.0; no left terms: 0.0).
template <int L, int R>
[[gnu::always_inline]] inline void row_type_sums(const LaneEntries& e, std::size_t lanes,
                                                 double* __restrict sum, std::size_t sum_stride) {
  std::array<const double*__restrict, L + R> mass, damping;
  std::array<double, L + R> m, c;
  for (int k = 0; k < L + R; ++k) {
    const auto i = static_cast<std::size_t>(k);
    mass[i] = e.mass[i];
    damping[i] = e.damping[i];
    m[i] = e.m[i];
    c[i] = e.c[i];
  }
  for (std::size_t b = 0; b < lanes; ++b) {
    double left = 0.0;
    for (std::size_t k = 0; k < L; ++k) left += m[k] * mass[k][b] + c[k] * damping[k][b];
    double right = m[L] * mass[L][b] + c[L] * damping[L][b];
    for (std::size_t k = L + 1; k < L + R; ++k) right += m[k] * mass[k][b] + c[k] * damping[k][b];
    sum[b * sum_stride] = left + right;
  }
}

/// row_type_sums for the entry counts it is compiled for (left 0..kSide, right 1..kSide): false
/// for any other, which the caller sums entry by entry.
template <std::size_t... kKeys>
[[gnu::always_inline]] inline bool row_type_sums_for(std::index_sequence<kKeys...>, const LaneEntries& e,
                                                     std::size_t lanes, double* __restrict sum,
                                                     std::size_t sum_stride) {
  constexpr int kRight = LaneEntries::kSide;
  const auto key = static_cast<std::size_t>(e.left * kRight + (e.right - 1));
  return ((key == kKeys
               ? (row_type_sums<static_cast<int>(kKeys) / kRight, static_cast<int>(kKeys) % kRight + 1>(
                      e, lanes, sum, sum_stride),
                  true)
               : false) ||
          ...);
}

/// One row type's products over `lanes` bays into sum[b * sum_stride] (row_type_sums); false, and
/// nothing written, when it has more than LaneEntries::kSide entries on a side.
DATI_CPU_CLONES bool add_row_type(const LaneEntries& e, std::size_t lanes, double* __restrict sum,
                                  std::size_t sum_stride) {
  if (e.left < 0 || e.left > LaneEntries::kSide || e.right < 1 || e.right > LaneEntries::kSide) return false;
  return row_type_sums_for(std::make_index_sequence<(LaneEntries::kSide + 1) * LaneEntries::kSide>{}, e,
                           lanes, sum, sum_stride);
}

/// The bays [bay_begin, bay_end) of the lanes, every row of which is read: a transposition, the
/// period a compile-time constant for the common bays (kPeriod > 0) or a run-time one (0).
template <std::size_t kPeriod>
[[gnu::always_inline]] inline void transpose_bays(const double* __restrict mass,
                                                  const double* __restrict damping,
                                                  std::size_t period_at_run_time, std::size_t bay_begin,
                                                  std::size_t bay_end, std::size_t lane_stride,
                                                  double* __restrict lane_mass,
                                                  double* __restrict lane_damping) {
  const std::size_t period = kPeriod > 0 ? kPeriod : period_at_run_time;
  for (std::size_t t = 0; t < period; ++t) {
    double* __restrict const mass_lane = lane_mass + t * lane_stride;
    double* __restrict const damping_lane = lane_damping + t * lane_stride;
    for (std::size_t b = bay_begin; b < bay_end; ++b) {
      mass_lane[b] = mass[b * period + t];
      damping_lane[b] = damping[b * period + t];
    }
  }
}

/// The mass and damping predictors of `width` bays in lanes, by row type, from the rows' natural
/// order: row first + t + b * period at lane_mass[t * lane_stride + b] (and lane_damping), for t in
/// [0, period) and b in [0, width); the rows outside [lowest, highest) are zero (no entry reads
/// them). Row q's predictors are at mass[q - base] and damping[q - base].
DATI_CPU_CLONES void lay_out_lanes(const double* __restrict mass, const double* __restrict damping,
                                   std::ptrdiff_t base, std::ptrdiff_t first, std::size_t period,
                                   std::size_t width, std::ptrdiff_t lowest, std::ptrdiff_t highest,
                                   std::size_t lane_stride, double* __restrict lane_mass,
                                   double* __restrict lane_damping) {
  const auto step = static_cast<std::ptrdiff_t>(period);
  const auto lanes = static_cast<std::ptrdiff_t>(width);
  // The bays [begin, end) whose rows first + b * step + [0, step) all lie in [lowest, highest).
  const std::ptrdiff_t begin =
      std::clamp<std::ptrdiff_t>(first >= lowest ? 0 : (lowest - first + step - 1) / step, 0, lanes);
  const std::ptrdiff_t end =
      std::clamp<std::ptrdiff_t>(highest > first ? (highest - first) / step : 0, begin, lanes);
  const auto edge_bay = [&](std::ptrdiff_t b) {
    for (std::ptrdiff_t t = 0; t < step; ++t) {
      const std::ptrdiff_t row = first + b * step + t;
      const bool read = row >= lowest && row < highest;
      const std::size_t lane = static_cast<std::size_t>(t) * lane_stride + static_cast<std::size_t>(b);
      lane_mass[lane] = read ? mass[row - base] : 0.0;
      lane_damping[lane] = read ? damping[row - base] : 0.0;
    }
  };
  for (std::ptrdiff_t b = 0; b < begin; ++b) edge_bay(b);
  const double* mass_rows = mass + (first - base);
  const double* damping_rows = damping + (first - base);
  const auto bay_begin = static_cast<std::size_t>(begin), bay_end = static_cast<std::size_t>(end);
  switch (period) {
    case 6:  // a rigid-sleeper bay
      transpose_bays<6>(mass_rows, damping_rows, period, bay_begin, bay_end, lane_stride, lane_mass,
                        lane_damping);
      break;
    case 12:  // a beam-sleeper bay
      transpose_bays<12>(mass_rows, damping_rows, period, bay_begin, bay_end, lane_stride, lane_mass,
                         lane_damping);
      break;
    default:
      transpose_bays<0>(mass_rows, damping_rows, period, bay_begin, bay_end, lane_stride, lane_mass,
                        lane_damping);
  }
  for (std::ptrdiff_t b = end; b < lanes; ++b) edge_bay(b);
}

/// The fused pass, compiled for a fixed number of load columns (kColumns >= 0) so that the
/// superposition and the zeroing of the load columns unroll, or for any (kColumns = -1). The rows
/// are updated a block ahead of the products; a row's product gathers both triangles of M and C
/// (no scatter into rows not yet written, no zero-filling of column 0). Returns true when every
/// new acceleration is finite.
template <int kColumns>
bool advance_kernel(const AdvanceArguments& p) {
  const std::size_t columns = kColumns >= 0 ? static_cast<std::size_t>(kColumns) : p.columns;
  const std::size_t stride = 1 + columns;
  const double* solved = p.solved;
  double* next = p.next;
  unsigned bad = 0;  // non-zero once a new acceleration is not finite
  const std::size_t n = p.n, bandwidth = p.bandwidth, first = p.first, end = p.end;
  // The predictors of rows [base, base + capacity); base may lie before row 0 (those rows' are zero
  // and never read).
  std::ptrdiff_t base = static_cast<std::ptrdiff_t>(first) - static_cast<std::ptrdiff_t>(bandwidth);
  const auto slot = [&](std::size_t r) { return static_cast<std::ptrdiff_t>(r) - base; };
  // Room up to row `high` (exclusive), keeping the rows from `keep` on: shifts them to the front.
  const auto make_room = [&](std::size_t keep, std::size_t high) {
    if (slot(high) <= static_cast<std::ptrdiff_t>(p.capacity)) return;
    const std::ptrdiff_t from = slot(keep), to = static_cast<std::ptrdiff_t>(p.capacity);
    std::copy(p.mass + from, p.mass + to, p.mass);
    std::copy(p.damping + from, p.damping + to, p.damping);
    base = static_cast<std::ptrdiff_t>(keep);
  };
  const auto zero_predictors = [&](std::size_t from, std::size_t to) {
    std::fill(p.mass + slot(from), p.mass + slot(to), 0.0);
    std::fill(p.damping + slot(from), p.damping + slot(to), 0.0);
  };

  // The next right-hand side's load columns of a row: zero (the loads' solutions are added later).
  const auto zero_load_columns = [&](double* row_out) {
    if constexpr (kColumns > 0) {
      for (int c = 1; c <= kColumns; ++c) row_out[c] = 0.0;
    } else if constexpr (kColumns < 0) {
      std::fill(row_out + 1, row_out + stride, 0.0);
    }
  };
  // Rows [b0, b1) of the state: superposition (with load columns: u_free + sum_j G_j f_j of each
  // row, into a block of scratch) and Newmark update; their next predictors.
  const auto update = [&](std::size_t b0, std::size_t b1) {
    const double* u_new = solved + b0;
    if constexpr (kColumns != 0) {
      for (std::size_t r = b0; r < b1; ++r) {
        const double* row = solved + r * stride;
        double sum = row[0];
        for (std::size_t j = 0; j < columns; ++j) sum += row[1 + j] * p.column_loads[j];
        p.superposed[r - b0] = sum;
      }
      u_new = p.superposed;
    }
    bad |=
        update_rows(p, b1 - b0, u_new, p.u + b0, p.v + b0, p.a + b0, p.mass + slot(b0), p.damping + slot(b0))
            ? 0u
            : 1u;
  };
  // Row i of M (a0 u + a2 v + a3 a) + C (a1 u + a4 v + a5 a) into the next right-hand side, from
  // the predictors of rows i - bandwidth .. i + bandwidth: the lower triangle's terms in ascending
  // column from zero, the diagonal's and the upper triangle's, then the two added (the sums, in
  // their order, of the scatter-and-gather pass this replaces).
  const auto row_products = [&](std::size_t from, std::size_t to) {
    // Locals, so that the row loop keeps them in registers (the stores into `next` may not alias).
    const std::uint32_t* __restrict const row_pattern = p.row_pattern;
    const std::uint32_t* __restrict const pattern_start = p.pattern_start;
    const std::uint32_t* __restrict const diagonal_of = p.diagonal;
    const std::int32_t* __restrict const offsets = p.offsets;
    const double* __restrict const values = p.values;
    const double* __restrict const mass_at = p.mass + slot(from);
    const double* __restrict const damping_at = p.damping + slot(from);
    double* __restrict const out = next + from * stride;
    for (std::size_t k = 0; k < to - from; ++k) {
      const std::uint32_t row = row_pattern[from + k];
      const std::size_t begin = pattern_start[row], diagonal = diagonal_of[row],
                        row_end = pattern_start[row + 1];
      const double* mass = mass_at + k;
      const double* damping = damping_at + k;
      double from_left = 0.0;
      for (std::size_t e = begin; e < diagonal; ++e) {
        const std::ptrdiff_t j = offsets[e];
        from_left += values[2 * e] * mass[j] + values[2 * e + 1] * damping[j];
      }
      double from_right = values[2 * diagonal] * mass[0] + values[2 * diagonal + 1] * damping[0];
      for (std::size_t e = diagonal + 1; e < row_end; ++e) {
        const std::ptrdiff_t j = offsets[e];
        from_right += values[2 * e] * mass[j] + values[2 * e + 1] * damping[j];
      }
      double* row_out = out + k * stride;
      row_out[0] = from_left + from_right;
      zero_load_columns(row_out);
    }
  };
  // The same products for the rows of `bays` whole bays from row `first` of a bay run, one row type
  // at a time over all the bays (each bay a lane: the same operations in the same order as
  // row_products, on contiguous arrays the compiler vectorizes). The predictors are first laid out
  // by row type: row first + t + (b - halo) * period at lane_mass[t * lane_stride + b].
  const std::size_t period = p.period, halo = p.halo, lane_stride = kLaneBays + 2 * halo;
  const auto lane_products = [&](std::size_t first_row, std::size_t bays) {
    const auto signed_first = static_cast<std::ptrdiff_t>(first_row);
    const auto lowest = std::max<std::ptrdiff_t>(0, signed_first - static_cast<std::ptrdiff_t>(bandwidth));
    const auto highest =
        static_cast<std::ptrdiff_t>(std::min(n, first_row + bays * period + bandwidth));  // exclusive
    const std::size_t width = bays + 2 * halo;
    lay_out_lanes(p.mass, p.damping, base, signed_first - static_cast<std::ptrdiff_t>(halo * period), period,
                  width, lowest, highest, lane_stride, p.lane_mass, p.lane_damping);
    double* __restrict const left = p.lane_left;
    double* __restrict const right = p.lane_right;
    // Where the lanes of row type t's entry at `offset` read: the row type and bay of t + offset.
    const auto source = [&](std::size_t t, std::int32_t offset) {
      const auto signed_period = static_cast<std::ptrdiff_t>(period);
      std::ptrdiff_t type = static_cast<std::ptrdiff_t>(t) + offset, bay = 0;
      for (; type < 0; type += signed_period) --bay;  // |offset| <= bandwidth: a few turns at most
      for (; type >= signed_period; type -= signed_period) ++bay;
      return type * static_cast<std::ptrdiff_t>(lane_stride) + static_cast<std::ptrdiff_t>(halo) + bay;
    };
    const auto add_terms = [&](LaneSum kind, double* sum, std::size_t t, std::size_t e) {
      const std::ptrdiff_t at = source(t, p.offsets[e]);
      add_lane_terms(kind, bays, p.values[2 * e], p.values[2 * e + 1], p.lane_mass + at, p.lane_damping + at,
                     sum);
    };
    for (std::size_t t = 0; t < period; ++t) {
      const std::uint32_t pattern = p.row_pattern[first_row + t];
      const std::size_t begin = p.pattern_start[pattern], diagonal = p.diagonal[pattern],
                        row_end = p.pattern_start[pattern + 1];
      // All the row type's entries in one loop when it has few a side (add_row_type), else entry by
      // entry into the two partial sums.
      LaneEntries entries;
      entries.left = static_cast<int>(diagonal - begin);
      entries.right = static_cast<int>(row_end - diagonal);
      const bool fused = entries.left <= LaneEntries::kSide && entries.right <= LaneEntries::kSide;
      if (fused) {
        for (std::size_t e = begin; e < row_end; ++e) {
          const std::ptrdiff_t at = source(t, p.offsets[e]);
          const std::size_t k = e - begin;
          entries.mass[k] = p.lane_mass + at;
          entries.damping[k] = p.lane_damping + at;
          entries.m[k] = p.values[2 * e];
          entries.c[k] = p.values[2 * e + 1];
        }
      }
      double* const out = next + (first_row + t) * stride;
      const std::size_t out_stride = period * stride;
      if (fused && add_row_type(entries, bays, out, out_stride)) {
        if constexpr (kColumns != 0) {
          for (std::size_t b = 0; b < bays; ++b) zero_load_columns(out + b * out_stride);
        }
      } else {
        if (begin == diagonal) {
          std::fill(left, left + bays, 0.0);
        } else {
          add_terms(LaneSum::kFromZero, left, t, begin);
          for (std::size_t e = begin + 1; e < diagonal; ++e) add_terms(LaneSum::kAdd, left, t, e);
        }
        add_terms(LaneSum::kAssign, right, t, diagonal);
        for (std::size_t e = diagonal + 1; e < row_end; ++e) add_terms(LaneSum::kAdd, right, t, e);
        for (std::size_t b = 0; b < bays; ++b) {
          double* row_out = out + b * out_stride;
          row_out[0] = left[b] + right[b];
          zero_load_columns(row_out);
        }
      }
    }
  };
  // Rows [from, to): the whole bays of bay runs in lanes, kLaneBays at a time, the rest row by row.
  const auto products = [&](std::size_t from, std::size_t to) {
    std::size_t row = from;
    const FullRows::BayRun* run = std::upper_bound(
        p.runs, p.runs_end, from,
        [&](std::size_t r, const FullRows::BayRun& x) { return r < x.first + x.bays * period; });
    for (; run != p.runs_end && run->first < to; ++run) {
      const std::size_t start = std::max(row, run->first),
                        stop = std::min(to, run->first + run->bays * period);
      const std::size_t lanes_first = run->first + (start - run->first + period - 1) / period * period;
      const std::size_t lanes_end = run->first + (stop - run->first) / period * period;
      if (lanes_end <= lanes_first) continue;
      row_products(row, lanes_first);
      for (std::size_t r = lanes_first; r < lanes_end;) {
        const std::size_t bays = std::min(kLaneBays, (lanes_end - r) / period);
        lane_products(r, bays);
        r += bays * period;
      }
      row = lanes_end;
    }
    row_products(row, to);
  };
  // The rows outside the pass contribute nothing: zero predictors before and after it (those rows'
  // state is zero: advance_range's precondition).
  std::fill(p.mass, p.mass + bandwidth, 0.0);
  std::fill(p.damping, p.damping + bandwidth, 0.0);
  std::size_t product_row = first;
  for (std::size_t b0 = first; b0 < end;) {
    const std::size_t b1 = std::min(end, (b0 / kAdvanceBlock + 1) * kAdvanceBlock);
    make_room(product_row > bandwidth ? product_row - bandwidth : 0, b1);
    update(b0, b1);
    if (b1 < end && product_row + bandwidth < b1) {  // the rows whose neighbours are all updated
      products(product_row, b1 - bandwidth);
      product_row = b1 - bandwidth;
    }
    b0 = b1;
  }
  const std::size_t tail = std::min(n, end + bandwidth);
  make_room(product_row > bandwidth ? product_row - bandwidth : 0, tail);
  zero_predictors(end, tail);
  if (product_row < end) products(product_row, end);
  return bad == 0;
}

}  // namespace

bool TrackStepper::advance(const double* column_loads) {
  return advance_range(column_loads, 0, n_);
}

void TrackStepper::clear_rows(DofIndex first, DofIndex end) {
  first = std::max<DofIndex>(first, 0);
  end = std::min(end, n_);
  if (end <= first) return;
  const auto begin = static_cast<std::ptrdiff_t>(first), stop = static_cast<std::ptrdiff_t>(end);
  std::fill(u_.begin() + begin, u_.begin() + stop, 0.0);
  std::fill(v_.begin() + begin, v_.begin() + stop, 0.0);
  std::fill(a_.begin() + begin, a_.begin() + stop, 0.0);
  rhs_.middleRows(first, end - first).setZero();
}

void TrackStepper::solve_window(DofIndex first, DofIndex end) {
  solver_.solve_window(rhs_.middleRows(first, end - first), first);
}

bool TrackStepper::advance_range(const double* column_loads, DofIndex first, DofIndex end) {
  if (first < 0 || end > n_ || end < first) {
    throw std::invalid_argument("TrackStepper::advance_range: rows [" + std::to_string(first) + ", " +
                                std::to_string(end) + ") outside [0, " + std::to_string(n_) + ")");
  }
  AdvanceArguments p{};
  p.n = static_cast<std::size_t>(n_);
  p.first = static_cast<std::size_t>(first);
  p.end = static_cast<std::size_t>(end);
  p.columns = static_cast<std::size_t>(columns_);
  p.bandwidth = static_cast<std::size_t>(operators_.bandwidth());
  p.a0 = newmark_.a0();
  p.a2 = newmark_.a2();
  p.a3 = newmark_.a3();
  p.a6 = newmark_.a6();
  p.a7 = newmark_.a7();
  p.step = coefficients_;
  p.solved = rhs_.data();
  p.next = rhs_.data();  // in place: see AdvanceArguments
  p.column_loads = column_loads;
  p.u = u_.data();
  p.v = v_.data();
  p.a = a_.data();
  p.row_pattern = rows_.row_pattern();
  p.pattern_start = rows_.pattern_start();
  p.offsets = rows_.offsets();
  p.values = rows_.values();
  p.diagonal = rows_.diagonal();
  p.capacity = mass_predictors_.size();
  p.mass = mass_predictors_.data();
  p.damping = damping_predictors_.data();
  p.runs = rows_.bay_runs().data();
  p.runs_end = p.runs + rows_.bay_runs().size();
  p.period = rows_.period();
  p.halo = lane_halo_;
  p.lane_mass = lane_mass_.data();
  p.lane_damping = lane_damping_.data();
  p.lane_left = lane_left_.data();
  p.lane_right = lane_right_.data();
  p.superposed = superposed_.data();
  bool finite = false;
  switch (columns_) {  // a train of up to two half cars, or moving forces, unrolled
    case 0:
      finite = advance_kernel<0>(p);
      break;
    case 4:
      finite = advance_kernel<4>(p);
      break;
    case 8:
      finite = advance_kernel<8>(p);
      break;
    default:
      finite = advance_kernel<-1>(p);
      break;
  }
  add_support_correction(first, end);
  // An overflow of v alone (finite a, infinite v) is not flagged here but shows in the next step's a.
  return finite;
}

// flatten: the correction's visitors inlined into its loop over the sleepers.
[[gnu::flatten]] void TrackStepper::add_support_correction(DofIndex first, DofIndex end) {
  // A varying support's part of the next right-hand side (SupportCorrection), from the new state
  // of rows [first, end) (zero outside, as the fused pass reads it), into rows [first, end).
  const SupportCorrection& correction = operators_.correction();
  if (correction.empty()) return;
  const StepCoefficients& c = coefficients_;
  const auto stride = static_cast<std::size_t>(1 + columns_);
  double* out = rhs_.data();
  const auto predictor = [&](int m, DofIndex dof) {
    const auto k = static_cast<std::size_t>(dof);
    return m == 0 ? c.m_u * u_[k] + c.m_v * v_[k] + c.m_a * a_[k]
                  : c.c_u * u_[k] + c.c_v * v_[k] + c.c_a * a_[k];
  };
  const auto add = [&](DofIndex dof, double value) { out[static_cast<std::size_t>(dof) * stride] += value; };
  const auto inside = [&](DofIndex dof) { return dof >= first && dof < end; };
  const auto predictor_inside = [&](int m, DofIndex dof) { return inside(dof) ? predictor(m, dof) : 0.0; };
  const auto add_inside = [&](DofIndex dof, double value) {
    if (inside(dof)) add(dof, value);
  };
  const auto [from, to] = correction.sleepers_touching(first, end);
  const auto [inner_first, inner_end] = correction.sleepers_inside(first, end);
  correction.apply(from, inner_first, predictor_inside, add_inside);
  correction.apply(inner_first, inner_end, predictor, add);
  correction.apply(inner_end, to, predictor_inside, add_inside);
}

const TrackStepper::ColumnEntries& TrackStepper::column_entries(DofIndex dof) {
  // Fibonacci hashing: the kinks' DOFs lie a bay's DOFs apart, which a plain modulus would alias.
  const std::uint64_t hash = static_cast<std::uint64_t>(dof) * 0x9E3779B97F4A7C15ULL;
  ColumnEntries& kept = columns_kept_[static_cast<std::size_t>(hash >> (64 - kColumnSlotBits))];
  if (kept.dof == dof) return kept;
  kept.dof = dof;
  kept.count = 0;
  if (!operators_.correction().empty()) {
    kept.count = -1;  // its visits pass values of the moment
    return kept;
  }
  operators_.for_each_in_column(dof, [&](DofIndex row, const double* values) {
    if (kept.count < 0) return;
    if (kept.count == ColumnEntries::kMaxEntries) {
      kept.count = -1;
      return;
    }
    kept.rows[static_cast<std::size_t>(kept.count)] = row;
    kept.values[static_cast<std::size_t>(kept.count++)] = values;
  });
  return kept;
}

void TrackStepper::add_mass_damping_column(DofIndex dof, double mass_coefficient, double damping_coefficient,
                                           int column) {
  const auto stride = static_cast<std::size_t>(1 + columns_);
  double* out = rhs_.data() + column;
  const auto add = [&](DofIndex row, const double* values) {
    out[static_cast<std::size_t>(row) * stride] +=
        mass_coefficient * values[0] + damping_coefficient * values[1];
  };
  const ColumnEntries& kept = column_entries(dof);
  if (kept.count < 0) {
    operators_.for_each_in_column(dof, add);
    return;
  }
  for (int k = 0; k < kept.count; ++k)
    add(kept.rows[static_cast<std::size_t>(k)], kept.values[static_cast<std::size_t>(k)]);
}

void TrackStepper::subtract_internal_forces(double weight, DofIndex first, DofIndex end) {
  if (stiffness_and_damping_.size() == 0) {
    const MatrixCoefficients stiffness_and_damping[2] = {{1.0, 0.0, 0.0}, {0.0, 1.0, 0.0}};
    stiffness_and_damping_ = SymmetricSparse::from_track(track_, stiffness_and_damping);
  }
  const SymmetricSparse& a = stiffness_and_damping_;
  const std::uint32_t* row_pattern = a.row_pattern();
  const std::uint32_t* start = a.pattern_start();
  const std::int32_t* offsets = a.offsets();
  const double* values = a.values();
  const auto stride = static_cast<std::size_t>(1 + columns_);
  double* out = rhs_.data();
  // Rows from bandwidth before `first`: their entries reach into [first, end) (upper storage).
  const auto begin = static_cast<std::size_t>(std::max<DofIndex>(0, first - a.bandwidth()));
  for (std::size_t i = begin; i < static_cast<std::size_t>(std::min(end, n_)); ++i) {
    const std::uint32_t pattern = row_pattern[i];
    const std::size_t e0 = start[pattern], e1 = start[pattern + 1];
    double sum = values[2 * e0] * u_[i] + values[2 * e0 + 1] * v_[i];
    for (std::size_t e = e0 + 1; e < e1; ++e) {
      const std::size_t j = i + static_cast<std::size_t>(offsets[e]);
      const double k = values[2 * e], c = values[2 * e + 1];
      sum += k * u_[j] + c * v_[j];
      out[j * stride] -= weight * (k * u_[i] + c * v_[i]);
    }
    out[i * stride] -= weight * sum;
  }
  // A varying support's part, for the state on the rows the loop above reads as its rows.
  subtract_support_correction(weight, static_cast<DofIndex>(begin), std::min(end, n_));
}

[[gnu::flatten]] void TrackStepper::subtract_support_correction(double weight, DofIndex lo, DofIndex hi) {
  const SupportCorrection& correction = stiffness_and_damping_.correction();
  if (correction.empty()) return;
  const auto stride = static_cast<std::size_t>(1 + columns_);
  double* out = rhs_.data();
  const auto state = [&](int m, DofIndex dof) {
    const auto k = static_cast<std::size_t>(dof);
    return m == 0 ? u_[k] : v_[k];
  };
  const auto state_inside = [&](int m, DofIndex dof) { return dof >= lo && dof < hi ? state(m, dof) : 0.0; };
  const auto subtract = [&](DofIndex dof, double value) {
    out[static_cast<std::size_t>(dof) * stride] -= weight * value;
  };
  const auto [from, to] = correction.sleepers_touching(lo, hi);
  const auto [inner_first, inner_end] = correction.sleepers_inside(lo, hi);
  correction.apply(from, inner_first, state_inside, subtract);
  correction.apply(inner_first, inner_end, state, subtract);
  correction.apply(inner_end, to, state_inside, subtract);
}

DofIndex TrackStepper::first_non_finite() const {
  for (std::size_t i = 0; i < u_.size(); ++i) {
    if (!std::isfinite(u_[i]) || !std::isfinite(v_[i]) || !std::isfinite(a_[i]))
      return static_cast<DofIndex>(i);
  }
  return -1;
}

VehicleStepper::VehicleStepper(const model::TrainModel& train, const Newmark& newmark)
    : VehicleStepper(train, NewmarkIntegrator(newmark)) {}

VehicleStepper::VehicleStepper(const model::TrainModel& train, const TimeIntegrator& integrator)
    : train_(train), newmark_(integrator.relations()), coefficients_(integrator.coefficients()) {
  const auto n = static_cast<std::size_t>(train.dofs());
  contact_force_.assign(train.wheels.size(), 0.0);
  q_.assign(n, 0.0);
  qv_.assign(n, 0.0);
  qa_.assign(n, 0.0);
  q_free_.assign(n, 0.0);
  q_new_.assign(n, 0.0);
  if (train.vehicles == 0) return;
  const model::HalfCar& car = train.car;
  const model::HalfCarMatrix effective =
      car.stiffness + coefficients_.mass * car.mass + coefficients_.damping * car.damping;
  const Eigen::LLT<model::HalfCarMatrix> factor(effective);
  if (factor.info() != Eigen::Success) {
    throw std::runtime_error("VehicleStepper: the half car's effective stiffness is not positive definite");
  }
  effective_inverse_ = factor.solve(model::HalfCarMatrix::Identity());
  effective_inverse_ = 0.5 * (effective_inverse_ + effective_inverse_.transpose()).eval();
}

void VehicleStepper::prepare() {
  using Vector = model::HalfCarVector;
  const model::HalfCar& car = train_.car;
  for (int v = 0; v < train_.vehicles; ++v) {
    const std::size_t first = static_cast<std::size_t>(model::kHalfCarDofs * v);
    const Eigen::Map<const Vector> q(q_.data() + first), qv(qv_.data() + first), qa(qa_.data() + first);
    const StepCoefficients& c = coefficients_;
    const Vector mass_predictor = c.m_u * q + c.m_v * qv + c.m_a * qa;
    const Vector damping_predictor = c.c_u * q + c.c_v * qv + c.c_a * qa;
    Vector rhs = car.gravity_load + car.mass * mass_predictor + car.damping * damping_predictor;
    if (c.previous != 0.0) {
      Vector balance = car.gravity_load - car.stiffness * q - car.damping * qv;
      for (std::size_t w = 0; w < train_.wheels.size(); ++w) {
        if (train_.wheels[w].vehicle != v) continue;
        balance(model::half_car::wheelset(train_.wheels[w].axle)) -= contact_force_[w];
      }
      rhs += c.previous * balance;
    }
    Eigen::Map<Vector>(q_free_.data() + first) = effective_inverse_ * rhs;
  }
}

void VehicleStepper::set_contact_forces(const double* contact_forces) {
  std::copy(contact_forces, contact_forces + contact_force_.size(), contact_force_.begin());
}

double VehicleStepper::wheel_compliance(int wheel_i, int wheel_j) const {
  const model::Wheel& wi = train_.wheels[static_cast<std::size_t>(wheel_i)];
  const model::Wheel& wj = train_.wheels[static_cast<std::size_t>(wheel_j)];
  if (wi.vehicle != wj.vehicle) return 0.0;
  return effective_inverse_(model::half_car::wheelset(wi.axle), model::half_car::wheelset(wj.axle));
}

bool VehicleStepper::advance(const double* contact_forces) {
  const auto n = q_.size();
  for (std::size_t i = 0; i < n; ++i) q_new_[i] = q_free_[i];
  for (std::size_t w = 0; w < train_.wheels.size(); ++w) {
    const model::Wheel& wheel = train_.wheels[w];
    const double f = contact_forces[w];
    if (f == 0.0) continue;
    const std::size_t first = static_cast<std::size_t>(model::kHalfCarDofs * wheel.vehicle);
    const int column = model::half_car::wheelset(wheel.axle);
    for (int k = 0; k < model::kHalfCarDofs; ++k)
      q_new_[first + static_cast<std::size_t>(k)] -= effective_inverse_(k, column) * f;
  }
  newmark_.update(n, q_new_.data(), q_.data(), qv_.data(), qa_.data());
  set_contact_forces(contact_forces);
  double check = 0.0;
  for (std::size_t i = 0; i < n; ++i) check += q_[i] + qv_[i] + qa_[i];
  return std::isfinite(check);
}

int VehicleStepper::first_non_finite() const {
  for (std::size_t i = 0; i < q_.size(); ++i) {
    if (!std::isfinite(q_[i]) || !std::isfinite(qv_[i]) || !std::isfinite(qa_[i])) return static_cast<int>(i);
  }
  return -1;
}

UnitResponseCache::UnitResponseCache(const model::Track& track, LinearSolver& solver,
                                     const SymmetricSparse& mass_and_damping, double tolerance, int capacity,
                                     DofIndex reach)
    : track_(track), solver_(solver), operators_(mass_and_damping), tolerance_(tolerance) {
  if (!(tolerance >= 0.0) || capacity < 1 || reach < 0) {
    throw std::invalid_argument("UnitResponseCache: tolerance " + std::to_string(tolerance) + ", capacity " +
                                std::to_string(capacity) + " and reach " + std::to_string(reach) +
                                " must be >= 0, >= 1 and >= 0");
  }
  entries_.resize(static_cast<std::size_t>(capacity));
  slot_of_node_.assign(static_cast<std::size_t>(track.dofs().rail_nodes()), -1);
  const DofIndex n = track.dofs().size();
  // The window around a load: its reach, plus the bandwidth that M e_w and C e_w spread over.
  reach_ = reach > 0 ? std::min<DofIndex>(n, reach + mass_and_damping.bandwidth()) : 0;
  batch_ = RhsMatrix::Zero(reach_ > 0 ? std::min<DofIndex>(n, 2 * reach_ + 1) : n, 4);
}

void UnitResponseCache::open_batch(DofIndex center) {
  const DofIndex n = track_.dofs().size();
  batch_first_ = reach_ > 0 ? std::clamp<DofIndex>(center - reach_, 0, n - batch_.rows()) : 0;
  batch_.setZero();
}

void UnitResponseCache::solve_into(Entry& entry, int columns) {
  if (reach_ > 0) {
    solver_.solve_window(batch_, batch_first_);
  } else {
    solver_.solve(batch_);
  }
  const DofIndex rows = batch_.rows();
  // The window: every DOF where some column reaches tolerance x that column's largest magnitude.
  double largest[4] = {0.0, 0.0, 0.0, 0.0};
  for (DofIndex r = 0; r < rows; ++r) {
    for (int c = 0; c < columns; ++c) largest[c] = std::max(largest[c], std::abs(batch_(r, c)));
  }
  DofIndex first = rows, last = -1;
  for (DofIndex r = 0; r < rows; ++r) {
    for (int c = 0; c < columns; ++c) {
      if (std::abs(batch_(r, c)) > tolerance_ * largest[c]) {
        first = std::min(first, r);
        last = std::max(last, r);
      }
    }
  }
  if (last < first) first = last = 0;
  entry.first = batch_first_ + first;
  entry.size = last - first + 1;
  entry.values.resize(static_cast<std::size_t>(entry.size * columns));
  for (DofIndex r = 0; r < entry.size; ++r) {
    for (int c = 0; c < columns; ++c)
      entry.values[static_cast<std::size_t>(c * entry.size + r)] = batch_(first + r, c);
  }
  largest_ = std::max(largest_, entry.size);
}

void UnitResponseCache::add_link(DofIndex sleeper_dof, DofIndex ballast_dof) {
  open_batch(sleeper_dof);
  batch_(sleeper_dof - batch_first_, 0) = -1.0;
  batch_(ballast_dof - batch_first_, 0) = 1.0;
  // Columns 1..3 stay zero: solve them too (one solve shape for the solver), keep column 0.
  Entry entry;
  solve_into(entry, 1);
  links_.push_back(std::move(entry));
}

UnitResponseCache::Window UnitResponseCache::link(std::size_t l) const {
  const Entry& e = links_[l];
  return Window{e.first, e.size, 1, e.values.data()};
}

UnitResponseCache::Window UnitResponseCache::node(std::int64_t node, std::int64_t now) {
  int slot = slot_of_node_[static_cast<std::size_t>(node)];
  if (slot < 0) {
    // Evict the least recently used entry (never one stamped `now` while older ones exist).
    slot = 0;
    for (std::size_t k = 1; k < entries_.size(); ++k) {
      if (entries_[k].stamp < entries_[static_cast<std::size_t>(slot)].stamp) slot = static_cast<int>(k);
    }
    Entry& entry = entries_[static_cast<std::size_t>(slot)];
    if (entry.stamp == now) {
      throw std::logic_error("UnitResponseCache: capacity " + std::to_string(entries_.size()) +
                             " too small for the nodes of one step");
    }
    if (entry.node >= 0) slot_of_node_[static_cast<std::size_t>(entry.node)] = -1;
    const model::DofMap& dofs = track_.dofs();
    const DofIndex w = dofs.rail_deflection(node);
    open_batch(w);
    const DofIndex base = batch_first_;
    batch_(w - base, 0) = 1.0;
    batch_(w + 1 - base, 1) = 1.0;
    // Columns 2, 3: column w of M and of C.
    operators_.for_each_in_column(w, [&](DofIndex row, const double* values) {
      batch_(row - base, 2) += values[0];
      batch_(row - base, 3) += values[1];
    });
    solve_into(entry, 4);
    entry.node = node;
    slot_of_node_[static_cast<std::size_t>(node)] = slot;
    ++fills_;
  }
  Entry& entry = entries_[static_cast<std::size_t>(slot)];
  entry.stamp = now;
  return Window{entry.first, entry.size, 4, entry.values.data()};
}

DofIndex response_reach(const model::Track& track, LinearSolver& solver, double tolerance,
                        std::int64_t rail_node) {
  const model::DofMap& dofs = track.dofs();
  const DofIndex n = dofs.size();
  const DofIndex load = dofs.rail_deflection(std::clamp<std::int64_t>(rail_node, 0, dofs.rail_nodes() - 1));
  for (DofIndex half = 256;; half *= 2) {
    const DofIndex first = std::max<DofIndex>(0, load - half), end = std::min(n, load + half + 1);
    RhsMatrix rhs = RhsMatrix::Zero(end - first, 1);
    rhs(load - first, 0) = 1.0;
    solver.solve_window(rhs, first);
    double peak = 0.0;
    for (DofIndex r = 0; r < rhs.rows(); ++r) peak = std::max(peak, std::abs(rhs(r, 0)));
    DofIndex reach = 0;
    for (DofIndex r = 0; r < rhs.rows(); ++r) {
      if (std::abs(rhs(r, 0)) > tolerance * peak) reach = std::max(reach, std::abs(first + r - load));
    }
    if (2 * reach < half || (first == 0 && end == n)) return reach;
  }
}

std::vector<double> static_track_deflection(const model::Track& track, LinearSolver& solver,
                                            std::span<const double> x, std::span<const double> loads) {
  const TrackMatrixStream stiffness(track, 1.0, 0.0, 0.0);
  solver.factorize(stiffness);
  RhsMatrix rhs = RhsMatrix::Zero(track.dofs().size(), 1);
  for (std::size_t j = 0; j < x.size(); ++j) {
    const model::RailPoint point = track.rail_point(x[j]);
    for (std::size_t k = 0; k < point.dofs.size(); ++k) rhs(point.dofs[k], 0) += point.weights[k] * loads[j];
  }
  solver.solve(rhs);
  return std::vector<double>(rhs.data(), rhs.data() + rhs.size());
}

StaticTrackState static_track_state(const model::Track& track, LinearSolver& solver,
                                    std::span<const model::RailPatch> loads_at, std::span<const double> loads,
                                    const std::vector<model::UnilateralSupport>& links) {
  const TrackMatrixStream stiffness(track, 1.0, 0.0, 0.0);
  solver.factorize(stiffness);
  const auto links_count = static_cast<Eigen::Index>(links.size());
  RhsMatrix rhs = RhsMatrix::Zero(track.dofs().size(), 1 + links_count);
  for (std::size_t j = 0; j < loads_at.size(); ++j) {
    const model::RailPatch& patch = loads_at[j];
    for (int k = 0; k < patch.terms; ++k) {
      rhs(patch.dofs[static_cast<std::size_t>(k)], 0) +=
          patch.weights[static_cast<std::size_t>(k)] * loads[j];
    }
  }
  // Link l's pair load for a unit compression force: -1 on z_s (pushed up), +1 on z_b.
  for (Eigen::Index l = 0; l < links_count; ++l) {
    rhs(links[static_cast<std::size_t>(l)].sleeper_dof, 1 + l) = -1.0;
    rhs(links[static_cast<std::size_t>(l)].ballast_dof, 1 + l) = 1.0;
  }
  solver.solve(rhs);
  StaticTrackState state;
  state.displacement.assign(static_cast<std::size_t>(rhs.rows()), 0.0);
  for (Eigen::Index i = 0; i < rhs.rows(); ++i) state.displacement[static_cast<std::size_t>(i)] = rhs(i, 0);
  if (links.empty()) return state;
  Eigen::MatrixXd compliance(links_count, links_count);
  Eigen::VectorXd opening(links_count);
  for (Eigen::Index i = 0; i < links_count; ++i) {
    const model::UnilateralSupport& link = links[static_cast<std::size_t>(i)];
    opening(i) = rhs(link.sleeper_dof, 0) - rhs(link.ballast_dof, 0) - link.gap;
    for (Eigen::Index l = 0; l < links_count; ++l) {
      // Change of z_s - z_b at link i per newton at link l (positive: the link's own force opens it).
      compliance(i, l) = -(rhs(link.sleeper_dof, 1 + l) - rhs(link.ballast_dof, 1 + l));
    }
  }
  compliance = 0.5 * (compliance + compliance.transpose()).eval();  // equal to round-off of the solve
  const model::UnilateralStatics statics = model::solve_unilateral_statics(links, compliance, opening);
  state.iterations = statics.iterations;
  state.link_forces.assign(statics.forces.data(), statics.forces.data() + statics.forces.size());
  for (Eigen::Index i = 0; i < rhs.rows(); ++i) {
    double u = rhs(i, 0);
    for (Eigen::Index l = 0; l < links_count; ++l) u += rhs(i, 1 + l) * statics.forces(l);
    state.displacement[static_cast<std::size_t>(i)] = u;
  }
  return state;
}

}  // namespace dati::solver
