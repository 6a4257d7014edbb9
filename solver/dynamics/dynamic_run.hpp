#pragma once
// The dynamic run as the algorithm reads (docs/dynamics.md):
//
//   RunPlan plan(config);                           // solver/run_plan.hpp: track, train, profiles, steps
//   DynamicRun run(plan, solver, sink, control, timings);
//   run.start();                                    // static equilibrium or rest, step 0 recorded
//   while (run.step()) {}                           // one time step each
//   RunSummary summary = run.finish();
//
// Each step: place the wheels, assemble the loads (the track's free response, the wheels' patch
// loads and rail kinks, the links' pair loads), solve the track (its window), solve the contacts
// and unilateral links exactly, correct (superpose, integrator update, kinks), record. Two choices
// are made once, when the run is built: how the track is solved (TrackSolve: the whole track with a
// column per unknown, or the active window with cached unit responses) and what the train is
// (TrainSide: half cars whose wheels are unknowns, or moving forces). The sink protocol is
// solver/dynamic_analysis.hpp's. Nothing is allocated in step() (failure messages aside).

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "model/contact.hpp"
#include "model/irregularity.hpp"
#include "model/train.hpp"
#include "model/vehicle.hpp"
#include "model/wheel_defects.hpp"
#include "solver/contact_solver.hpp"
#include "solver/dynamic_analysis.hpp"
#include "solver/dynamic_system.hpp"
#include "solver/dynamics/active_window.hpp"
#include "solver/dynamics/envelopes.hpp"
#include "solver/dynamics/rail_kink.hpp"
#include "solver/dynamics/wheel_loads.hpp"
#include "solver/newmark.hpp"
#include "solver/run_plan.hpp"
#include "solver/time_integrator.hpp"

namespace dati::solver {

/// The wheels: positions, forces and what they load on the rail.
struct WheelState {
  std::vector<double> x;               ///< m
  std::vector<double> static_load;     ///< N
  std::vector<double> force;           ///< N, on the rail: the contact forces or the moving loads
  std::vector<double> previous_force;  ///< N, at t_n
  std::vector<double> rail;            ///< m, the rail deflection at each patch (mean, interior included)
  std::vector<model::RailPatch> patches;
  std::vector<RailKink> kinks;
  std::vector<KinkState> kink_state;  ///< the kinks as last added to the track state
};

/// The per-step unilateral problem: the wheels' contacts (half cars), then the links.
struct UnilateralState {
  explicit UnilateralState(std::size_t unknowns)
      : solver(static_cast<int>(unknowns)),
        delta(unknowns, 0.0),
        force(unknowns, 0.0),
        delta_free(unknowns, 0.0),
        compliance(unknowns * unknowns, 0.0) {}
  ContactSolver solver;
  std::vector<double> delta;       ///< m, compressions (a link's: its opening z_s - z_b - gap)
  std::vector<double> force;       ///< N, >= 0
  std::vector<double> delta_free;  ///< m
  std::vector<double> compliance;  ///< m/N, row-major
};

/// What the run records beside the sink's step records: probes, maxima, envelopes, snapshots.
struct RecordState {
  RunLayout layout;
  std::array<PointProbe, kProbeCount> probes;
  std::ptrdiff_t probe_link = -1;  ///< the link under the probe sleeper, if it is hanging
  std::optional<EnvelopeTracker> envelopes;
  TrackField snapshot;
  std::int64_t snapshot_interval = 0;
  StepRecord record;
  RunSummary summary;
};

class DynamicRun;

/// The right-hand side coefficients of a wheel's massless rail kink phi f (docs/dynamics.md
/// section 5): per unit force, mass * phi M + (damping * phi - speed * phi') C on its DOFs, plus
/// phi f_n / dt C from the force of the last step.
struct KinkLoad {
  double mass = 0.0;     ///< 1/s^2
  double damping = 0.0;  ///< 1/s
  double speed = 0.0;    ///< m/s
};

/// How the track half of a step is solved: chosen once per run.
class TrackSolve {
 public:
  virtual ~TrackSolve() = default;
  /// After the first right-hand side (the windowed step scans the initial state).
  virtual void begin() = 0;
  /// Before the loads: the windowed step opens this step's window (the full step: nothing).
  virtual void open_window() = 0;
  /// Wheel j as a contact unknown: its unit patch load and its kink's inertia and damping.
  virtual void add_unknown_wheel(std::size_t j, std::int64_t step) = 0;
  /// The links' unit pair loads (the full step's columns; the windowed step caches them).
  virtual void add_link_loads() = 0;
  virtual void solve() = 0;
  /// Unknown k's unit response at DOF d (m/N), after solve().
  virtual double unit_response(std::size_t k, DofIndex d) const = 0;
  /// Unknown k's unit response observed over a wheel's patch, sum_t weights_t unit_response(k,
  /// dofs_t) summed in t order (m/N).
  virtual double patch_response(std::size_t k, const model::RailPatch& patch) const = 0;
  /// The solution's column 0 += the unknowns' responses times their forces (the windowed step;
  /// the full step superposes in advance()).
  virtual void superpose(const std::vector<double>& force) = 0;
  /// u_{n+1} from the solution, the integrator update and the next right-hand side; false when
  /// the state is not finite.
  virtual bool advance(const std::vector<double>& force) = 0;
  /// After the kinks are back in the state.
  virtual void close_window() = 0;
  /// The DOFs whose state may be non-zero (the envelopes are updated there).
  virtual DofRange live() const = 0;
  /// The window figures that are known at the end (mean window).
  virtual void summarize(WindowSummary& summary) const = 0;
};

/// The train's side of a step: chosen once per run.
class TrainSide {
 public:
  virtual ~TrainSide() = default;
  /// The initial state of the vehicles and wheel unknowns (start = static or rest).
  virtual void start(DynamicRun& run) = 0;
  /// Wheel j's load on the track this step.
  virtual void add_wheel_load(std::size_t j, std::int64_t step) = 0;
  /// The vehicles' free response (before the contact solve).
  virtual void prepare() = 0;
  /// The force wheel j puts on the rail (N), from the unknowns' forces.
  virtual double wheel_force(std::size_t j, const std::vector<double>& unknown_force) const = 0;
  /// The vehicles' update with the contact forces; false when not finite.
  virtual bool advance(const double* contact_force) = 0;
};

class DynamicRun {
 public:
  DynamicRun(const RunPlan& plan, LinearSolver& solver, ResultSink& sink, const RunControl& control,
             DynamicTimings& timings);
  DynamicRun(const DynamicRun&) = delete;
  DynamicRun& operator=(const DynamicRun&) = delete;
  ~DynamicRun();

  /// The initial state, sink.begin and the record of step 0, the first right-hand side.
  void start();
  /// One time step; false when the run is over (all steps done, or a stop requested).
  bool step();
  /// Envelopes and summary to the sink; the summary.
  RunSummary finish();

  // The parts the strategies share.
  const RunPlan& plan() const { return plan_; }
  TrackStepper& track_stepper() { return track_; }
  VehicleStepper& vehicles() { return vehicles_; }
  WheelState& wheels() { return wheels_; }
  UnilateralState& unilateral() { return unilateral_; }
  TrackSolve& track_solve() { return *track_solve_; }
  KinkLoad kink_load() const { return kink_load_; }
  /// Wheel j's patch load and kink terms, scaled by `scale`, in right-hand side column `column`.
  void add_wheel_column(std::size_t j, int column, double scale);

 private:
  WheelState make_wheels() const;
  StaticTrackState static_state();
  TrackStepper make_track_stepper();
  DofIndex measure_reach();
  void make_record();
  void start_links();

  void place_wheels(double time);
  void assemble_loads();
  void solve_track();
  void solve_contact();
  void set_compliance();
  void set_link_laws();
  [[noreturn]] void contact_failure(const ContactSolution& solution);
  void correct();
  void record();
  void add_previous_loads();
  void lap(double& counter);  ///< adds the time since the last lap to `counter`

  void gather_wheel_forces();
  void update_rail_at_wheels();
  void compute_kinks();
  void apply_kinks(double sign);
  double observe(std::size_t i, std::size_t column) const;
  void emit();
  void write_snapshot(std::span<const double> u);
  RunSummary finish(RunStatus status, std::int64_t steps_done);
  [[noreturn]] void fail(const std::string& what);
  std::string describe_time() const;

  using Clock = std::chrono::steady_clock;
  const RunPlan& plan_;
  LinearSolver& solver_;
  ResultSink& sink_;
  const RunControl& control_;
  DynamicTimings& timings_;
  Clock::time_point run_start_;
  WheelState wheels_;
  StaticTrackState static_state_;
  TrackStepper track_;
  DofIndex reach_ = 0;
  VehicleStepper vehicles_;
  std::optional<UnitResponseCache> responses_;
  UnilateralState unilateral_;
  KinkShape kink_shape_;
  KinkLoad kink_load_;
  RecordState out_;
  std::unique_ptr<TrackSolve> track_solve_;
  std::unique_ptr<TrainSide> train_side_;
  Clock::time_point last_lap_;
  std::int64_t step_ = 0;
  double time_ = 0.0;
  RunStatus status_ = RunStatus::Completed;
  bool over_ = false;
};

}  // namespace dati::solver
