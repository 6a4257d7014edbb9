#pragma once
// The two linear halves of a coupled train-track Newmark step, each with a constant effective
// stiffness factorized once. A step of the coupled system is
//   1. each half's free-response right-hand side from the Newmark predictors (the track's is built
//      by the previous step's advance(), or by prepare() before the first step; the vehicles'
//      by VehicleStepper::prepare());
//   2. the track solves [free | unit load at each contact point] in ONE multi-column solve, the
//      vehicles apply their precomputed inverse (10 x 10 per car);
//   3. the contact forces f come from the non-linear contact equations on those responses
//      (solver/contact_solver.hpp);
//   4. advance(f): superpose u = u_free + sum_j G_j f_j (track), q = q_free - sum_j H_j f_j
//      (vehicles: the contact force pushes the wheel up), then the Newmark update of v and a (and,
//      for the track, the next step's right-hand side in the same pass).
// Since both halves are linear, this equals the fully coupled implicit Newmark step with the exact
// contact law. State vectors are owned here; nothing is allocated after construction.

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "model/track.hpp"
#include "model/vehicle.hpp"
#include "solver/linear_solver.hpp"
#include "solver/newmark.hpp"
#include "solver/sparse_ops.hpp"
#include "solver/time_integrator.hpp"

namespace dati::solver {

/// Rows the fused advance pass updates ahead of its products (a power of two).
inline constexpr std::size_t kAdvanceBlock = 512;
/// Bays the advance pass's products take together (lanes) within a bay run (FullRows::bay_runs).
inline constexpr std::size_t kLaneBays = 128;

/// The track: M and C assembled once (SymmetricSparse, matrices 0 = M, 1 = C), K + a0 M + a1 C
/// factorized once through `solver`. `load_columns` unit-load columns follow the free column 0 in
/// the right-hand side (n x (1 + load_columns), row-major).
///
/// Use: set the state (zero by default), prepare(); then per step: add the step's loads to rhs(),
/// solve(), advance(loads). advance() makes ONE pass over the DOFs that both updates the state and
/// builds the next step's right-hand side in place of the solution it has consumed, so a step
/// touches the state and the right-hand side once outside the solve. After changing the state through the
/// writable spans, call prepare() again.
class TrackStepper {
 public:
  /// Factorizes the effective stiffness (solver.factorize, which analyzes on first use). State
  /// starts at zero, or with the displacement `initial_displacement` (size() values, taken over;
  /// empty = zero).
  TrackStepper(const model::Track& track, LinearSolver& solver, const Newmark& newmark, int load_columns,
               std::vector<double> initial_displacement = {});
  /// The same with any time integrator (solver/time_integrator.hpp): K + mass M + damping C is
  /// factorized, the predictors are the integrator's.
  TrackStepper(const model::Track& track, LinearSolver& solver, const TimeIntegrator& integrator,
               int load_columns, std::vector<double> initial_displacement = {});
  /// Moved (when returned), not copied: the kept columns (ColumnEntries) point into this stepper's
  /// own M and C, whose storage a move carries over and a copy would not.
  TrackStepper(TrackStepper&&) = default;
  TrackStepper(const TrackStepper&) = delete;
  TrackStepper& operator=(const TrackStepper&) = delete;

  DofIndex size() const { return n_; }
  int load_columns() const { return columns_; }
  const model::Track& track() const { return track_; }
  const Newmark& newmark() const { return newmark_; }
  const StepCoefficients& coefficients() const { return coefficients_; }
  const SymmetricSparse& mass_and_damping() const { return operators_; }

  /// Displacement (m, rad), velocity, acceleration at the current time; writable to set a state.
  std::span<double> displacement() { return u_; }
  std::span<double> velocity() { return v_; }
  std::span<double> acceleration() { return a_; }
  std::span<const double> displacement() const { return u_; }
  std::span<const double> velocity() const { return v_; }
  std::span<const double> acceleration() const { return a_; }

  /// rhs column 0 := M (m_u u + m_v v + m_a a) + C (c_u u + c_v v + c_a a) (StepCoefficients;
  /// Newmark: M (a0 u + a2 v + a3 a) + C (a1 u + a4 v + a5 a)); load columns := 0. External
  /// loads at t_{n+1} are then added by the caller (column 0 for known loads, columns 1.. for unit
  /// loads).
  void prepare();
  RhsMatrix& rhs() { return rhs_; }
  const RhsMatrix& rhs() const { return rhs_; }
  /// One solve() for all columns; afterwards column 0 is u_free and column 1 + j is G_j.
  void solve();
  /// u_{n+1} = column 0 + sum_j column (1 + j) * column_loads[j] (load_columns values; may be null
  /// when load_columns = 0), the Newmark update, and the next step's rhs() as prepare() would make
  /// it. Returns false when the new state is not finite (the state is then left as computed, for
  /// first_non_finite()).
  bool advance(const double* column_loads);
  /// The first DOF whose displacement, velocity or acceleration is not finite, or -1.
  DofIndex first_non_finite() const;
  /// rhs() column `column` += (mass_coefficient M + damping_coefficient C) e_dof: a load shaped like
  /// the mass and damping columns of one DOF (the inertia and damping of the massless rail kink,
  /// docs/dynamics.md section 5). O(bandwidth), no allocation.
  void add_mass_damping_column(DofIndex dof, double mass_coefficient, double damping_coefficient, int column);
  /// rhs column 0 -= weight (K u + C v) for the state on rows [first, end) (zero outside: the
  /// product reaches bandwidth() beyond). The generalized-alpha step's out-of-balance term of t_n
  /// (solver/time_integrator.hpp); K is assembled on first use. No allocation after that.
  void subtract_internal_forces(double weight, DofIndex first, DofIndex end);

  // ---- The active-window step (solver.window_tolerance > 0, docs/dynamics.md section 10). The
  // caller keeps the invariants: the state is zero outside the window of the last step, W, and the
  // right-hand side outside W +- bandwidth(); before solving on a new window it clears what lies
  // outside (clear_rows), after the solve it advances over the new window +- bandwidth().

  /// Half bandwidth of the M / C pattern (DOFs): a row of M u reaches this far.
  DofIndex bandwidth() const { return operators_.bandwidth(); }
  /// u, v, a and every right-hand side column := 0 on rows [first, end).
  void clear_rows(DofIndex first, DofIndex end);
  /// solver.solve_window on rows [first, end) of rhs(); rows outside must be zero (not read).
  void solve_window(DofIndex first, DofIndex end);
  /// advance() restricted to rows [first, end): the same fused pass, for a solution and a state that
  /// are zero outside [first + bandwidth(), end - bandwidth()) (clipped to the track). Rows outside
  /// [first, end) are not touched; the next right-hand side is complete on [first, end) and zero
  /// beyond. advance_range(loads, 0, size()) is advance(loads), operation for operation.
  bool advance_range(const double* column_loads, DofIndex first, DofIndex end);

 private:
  /// advance_range's part of a varying support (SymmetricSparse::correction()) on rows [first, end).
  void add_support_correction(DofIndex first, DofIndex end);
  /// subtract_internal_forces' part of a varying support, for the state on rows [lo, hi).
  void subtract_support_correction(double weight, DofIndex lo, DofIndex hi);

  /// The entries of one column of M and C as SymmetricSparse::for_each_in_column visits them, kept
  /// for the columns add_mass_damping_column was last asked for (a wheel's kink stays on the same
  /// nodes for many steps). count < 0: not kept (a varying support's correction, or too many).
  struct ColumnEntries {
    static constexpr int kMaxEntries = 32;
    DofIndex dof = -1;
    int count = 0;
    std::array<DofIndex, kMaxEntries> rows{};
    std::array<const double*, kMaxEntries> values{};
  };
  static constexpr int kColumnSlotBits = 6;
  static constexpr std::size_t kColumnSlots = std::size_t{1}
                                              << kColumnSlotBits;  ///< direct-mapped by a hash of the DOF
  const ColumnEntries& column_entries(DofIndex dof);

  const model::Track& track_;
  LinearSolver& solver_;
  Newmark newmark_;
  StepCoefficients coefficients_;
  DofIndex n_;
  int columns_;
  SymmetricSparse operators_;
  SymmetricSparse stiffness_and_damping_;  ///< K, C: generalized-alpha only
  std::vector<double> u_, v_, a_;
  RhsMatrix rhs_;  ///< this step's right-hand side, then its solution, then the next right-hand side
  FullRows rows_;  ///< operators_ by whole rows, for the gathering product of advance
  std::vector<double> mass_predictors_, damping_predictors_;  ///< of the rows around the pass
  std::vector<double> superposed_;                ///< a block's superposed displacements (load columns only)
  std::size_t lane_halo_ = 0;                     ///< bays either side of a lane chunk that its rows read
  std::vector<double> lane_mass_, lane_damping_;  ///< the chunk's predictors by row type
  std::array<ColumnEntries, kColumnSlots> columns_kept_{};
  std::vector<double> lane_left_, lane_right_;  ///< a row type's two partial sums
};

/// The train's half cars: per car K_v + a0 M_v + a1 C_v (identical cars share one inverse),
/// gravity on every car. Empty (dofs() = 0) for moving-force trains.
class VehicleStepper {
 public:
  VehicleStepper(const model::TrainModel& train, const Newmark& newmark);
  VehicleStepper(const model::TrainModel& train, const TimeIntegrator& integrator);

  int dofs() const { return train_.dofs(); }
  const model::TrainModel& train() const { return train_; }
  std::span<double> displacement() { return q_; }
  std::span<double> velocity() { return qv_; }
  std::span<double> acceleration() { return qa_; }
  std::span<const double> displacement() const { return q_; }
  std::span<const double> velocity() const { return qv_; }
  std::span<const double> acceleration() const { return qa_; }

  /// q_free = (K + a0 M + a1 C)^-1 (F_gravity + M (a0 q + a2 qv + a3 qa) + C (a1 q + a4 qv + a5 qa))
  /// (Newmark; with a TimeIntegrator its StepCoefficients, and previous (F_n - K q - C qv) with
  /// F_n = gravity and the contact forces of the last advance()).
  void prepare();
  /// The contact forces of t_n (N, upward on the wheels) for the next prepare(): the initial
  /// state's (advance() keeps them from then on).
  void set_contact_forces(const double* contact_forces);
  /// The free displacement of wheel j's wheelset (m, down) after prepare().
  double free_wheel_displacement(int wheel) const {
    return q_free_[static_cast<std::size_t>(train_.wheel_dof(wheel))];
  }
  /// Displacement of wheel i's wheelset per unit upward contact force on wheel j (m/N; 0 for wheels
  /// of different cars). Constant over the run.
  double wheel_compliance(int wheel_i, int wheel_j) const;
  /// q_{n+1} = q_free - sum_j H_j f_j (f: N, upward on the wheels), then the Newmark update.
  /// Returns false when the new state is not finite.
  bool advance(const double* contact_forces);
  /// The first vehicle DOF that is not finite, or -1.
  int first_non_finite() const;

 private:
  model::TrainModel train_;
  Newmark newmark_;
  StepCoefficients coefficients_;
  model::HalfCarMatrix effective_inverse_ = model::HalfCarMatrix::Zero();
  std::vector<double> q_, qv_, qa_, q_free_, q_new_;
  std::vector<double> contact_force_;  ///< N, at t_n
};

/// The effective stiffness's responses to unit loads at rail nodes, for the windowed step
/// (solver.window_tolerance > 0, docs/dynamics.md section 2): for rail node n,
///   Y(n) = K^-1 [e_w(n), e_theta(n), M e_w(n), C e_w(n)]      (m per N, per N m, ...)
/// -- a wheel's patch load and its rail kink's inertia and damping are combinations of these four
/// on the nodes they touch -- and for each unilateral link l the response to its pair load
/// (-1 on z_s, +1 on z_b). K^ is constant, so each response is solved once, when first needed (one
/// 4-column solve on `solver`, which must hold the factor of K^), and kept only on the window of
/// DOFs [first, first + size) outside which every column is below `tolerance` times its largest
/// magnitude (the responses decay by ~1e-3 per metre of rail for a 1e-4 s step: windows of a few
/// metres). Node entries are evicted least recently used; `capacity` must exceed the nodes needed in
/// one step. Memory: capacity windows, plus one n x 4 right-hand side for the fills.
class UnitResponseCache {
 public:
  /// One cached response: `width` columns of `size` values for DOFs first .. first+size-1, one
  /// column after the other (column c's row r at values[c * size + r]: each column contiguous, for
  /// the superposition's vectorized loop).
  struct Window {
    DofIndex first = 0;
    DofIndex size = 0;
    int width = 0;
    const double* values = nullptr;
    /// Column c's values.
    const double* column(int c) const { return values + static_cast<std::ptrdiff_t>(c) * size; }
    /// Column c at DOF d (0 outside the window).
    double at(DofIndex d, int c) const {
      const DofIndex r = d - first;
      return r >= 0 && r < size ? column(c)[r] : 0.0;
    }
  };

  /// `reach` (DOFs): each response is solved on the window [dof - reach, dof + reach] around its load
  /// (solver.solve_window; response_reach() measures it for the tolerance); 0 = the whole track.
  UnitResponseCache(const model::Track& track, LinearSolver& solver, const SymmetricSparse& mass_and_damping,
                    double tolerance, int capacity, DofIndex reach = 0);
  /// Adds link l's response (solved now, kept for the run); links are numbered in the order added.
  void add_link(DofIndex sleeper_dof, DofIndex ballast_dof);
  /// Node n's responses, solved first if they are not cached; stamps the entry with `now` (a step
  /// number) so that it is not evicted before entries used earlier. Valid until the next call that
  /// has to solve a node not cached.
  Window node(std::int64_t node, std::int64_t now);
  Window link(std::size_t l) const;
  std::int64_t fills() const { return fills_; }         ///< node responses solved so far
  DofIndex largest_window() const { return largest_; }  ///< DOFs, over all entries

 private:
  struct Entry {
    std::int64_t node = -1;
    std::int64_t stamp = -1;
    DofIndex first = 0, size = 0;
    std::vector<double> values;
  };
  /// Solves batch_ (its first `columns` columns, rows = DOFs batch_first_ ..) and keeps the part
  /// above tolerance in `entry`.
  void solve_into(Entry& entry, int columns);
  /// batch_ := zero on the window of DOFs [center - reach, center + reach] (clipped).
  void open_batch(DofIndex center);

  const model::Track& track_;
  LinearSolver& solver_;
  const SymmetricSparse& operators_;
  double tolerance_;
  std::vector<Entry> entries_, links_;
  std::vector<int> slot_of_node_;  ///< -1: not cached
  DofIndex reach_ = 0;
  RhsMatrix batch_;  ///< window x 4, rows = DOFs batch_first_ ..
  DofIndex batch_first_ = 0;
  std::int64_t fills_ = 0;
  DofIndex largest_ = 0;
};

/// How far the effective stiffness's inverse reaches: the largest distance, in DOFs, between the
/// deflection DOF of `rail_node` and a DOF whose response to a unit load there exceeds `tolerance`
/// times the response's peak (the solver must hold the factor of K^). Found with windowed solves
/// (solver.solve_window) on windows of growing size, until the reach lies in the inner half of the
/// window or the window is the whole track; so it touches only the factor around the node (the
/// dynamic run measures at the leading wheel's start). docs/dynamics.md section 10.
DofIndex response_reach(const model::Track& track, LinearSolver& solver, double tolerance,
                        std::int64_t rail_node);

/// The static deflection of the track under point loads P_j (N, down) at x_j: K u = sum_j N_j P_j,
/// factorizing K through `solver` (the solver is refactorized by whoever uses it next).
std::vector<double> static_track_deflection(const model::Track& track, LinearSolver& solver,
                                            std::span<const double> x, std::span<const double> loads);

/// A static state of the track with its unilateral supports (hanging sleepers).
struct StaticTrackState {
  std::vector<double> displacement;  ///< m, rad; every DOF
  std::vector<double> link_forces;   ///< N, >= 0, one per unilateral support (track.unilateral_supports())
  int iterations = 0;                ///< active-set iterations (0 without unilateral supports)
};

/// The static state under loads P_j (N, down) spread over the patches `loads_at` (their consistent
/// nodal loads), with the unilateral supports `links` (springs only): K u = sum_j B_j P_j +
/// sum_l f_l (e_zb - e_zs)_l, f_l = K_l (z_s - z_b - gap)+. K (without the links) is factorized once
/// through `solver`; one solve with 1 + links.size() columns gives the free deflection and each
/// link's response, and model::solve_unilateral_statics the link forces (exact, active set).
/// Throws std::runtime_error when the active set does not settle, NumericalFailure-free otherwise.
StaticTrackState static_track_state(const model::Track& track, LinearSolver& solver,
                                    std::span<const model::RailPatch> loads_at, std::span<const double> loads,
                                    const std::vector<model::UnilateralSupport>& links);

}  // namespace dati::solver
