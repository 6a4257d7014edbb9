#pragma once
// What an analysis hands to whoever records its results (io/ implements ResultSink with HDF5 and
// the JSON summary). Plain data, SI units, z positive downward; no file formats here.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "solver/linear_solver.hpp"

namespace dati::solver {

/// The fixed layout of a run, known before the first step.
/// The per-sleeper values of one support key that varies along the track (model::SupportProfile,
/// before the [defect.N] factors): name as the input writes it ("pad.stiffness"), SI unit, one value
/// per sleeper. The values are the Track's; valid while the RunPlan lives.
struct SupportColumn {
  std::string key;
  std::string unit;
  std::span<const double> values;
};

struct RunLayout {
  model::AnalysisType analysis = model::AnalysisType::Static;
  DofIndex dofs = 0;
  std::vector<double> rail_node_x;             ///< m, every rail node
  std::vector<double> sleeper_x;               ///< m, every sleeper
  int wheels = 0;                              ///< wheels of the train (single rail)
  int vehicle_dofs = 0;                        ///< 10 per half-car vehicle, 0 for moving forces
  std::vector<std::string> vehicle_dof_names;  ///< "vehicle 0 carbody bounce", ...
  std::int64_t probe_sleeper = 0;              ///< the middle sleeper
  double probe_midspan_x = 0.0;                ///< m, rail probe in the middle of the bay after it
  double time_step = 0.0;                      ///< s (dynamic)
  std::int64_t steps = 0;                      ///< planned time steps (dynamic)
  double static_wheel_load = 0.0;              ///< N, per wheel on the single rail (mean over wheels)
  std::vector<SupportColumn> supports;         ///< the support keys that vary, in SupportKey order
  std::int64_t planned_snapshots = 0;          ///< whole-track snapshot rows the run will write (0: none)
};

/// Displacement (m), velocity (m/s) and acceleration (m/s^2) of one probe.
struct ProbeValue {
  double displacement = 0.0;
  double velocity = 0.0;
  double acceleration = 0.0;
};

/// The four probes of the paper, in this order.
enum class Probe : int { RailMidspan = 0, RailSupport = 1, Sleeper = 2, Ballast = 3 };
inline constexpr int kProbeCount = 4;
inline constexpr const char* kProbeNames[kProbeCount] = {"rail_midspan", "rail_support", "sleeper",
                                                         "ballast"};

/// One time step's recorded values. Spans are valid during the call only.
struct StepRecord {
  std::int64_t step = 0;
  double time = 0.0;                       ///< s
  std::span<const double> wheel_position;  ///< m, x of each wheel
  std::span<const double> contact_force;   ///< N, each wheel, >= 0 (0 = loss of contact)
  /// m, rail deflection at each wheel's contact point, including the loaded element's interior
  /// compliance times the contact force (dynamic runs; empty where an analysis does not give it).
  std::span<const double> rail_deflection_at_wheel;
  std::span<const double> vehicle_displacement;  ///< vehicle DOFs (m, rad)
  std::span<const double> vehicle_velocity;
  std::span<const double> vehicle_acceleration;
  ProbeValue probe[kProbeCount];
  double pad_force = 0.0;      ///< N, rail-sleeper force at the probe sleeper, + compression
  double ballast_force = 0.0;  ///< N, sleeper-ballast force at the probe sleeper, + compression
};

/// Deflection of every rail node, sleeper and ballast mass (static result, snapshot, envelope row).
struct TrackField {
  std::vector<double> rail;     ///< m, per rail node
  std::vector<double> sleeper;  ///< m, per sleeper (rail-seat DOF)
  std::vector<double> ballast;  ///< m, per sleeper
};

/// Max/min over time of the displacement at every rail node, sleeper and ballast mass.
struct Envelopes {
  TrackField max;
  TrackField min;
};

/// Maxima of absolute values over the run (the JSON summary's "max" block).
struct Maxima {
  ProbeValue probe[kProbeCount];
  double wheel_rail_force_max = 0.0;   ///< N over all wheels
  double wheel_rail_force_min = 0.0;   ///< N over all wheels
  double rail_sleeper_force = 0.0;     ///< N, max |pad force| at the probe sleeper
  double sleeper_ballast_force = 0.0;  ///< N, max |ballast force| at the probe sleeper
};

enum class RunStatus { Completed, Interrupted, Failed };

/// The active-window step of a dynamic run (solver.window_tolerance > 0; docs/dynamics.md section 10).
struct WindowSummary {
  bool windowed = false;          ///< false: the full solve every step (the fields below are 0)
  double tolerance = 0.0;         ///< solver.window_tolerance
  std::int64_t reach_dofs = 0;    ///< measured reach of K^-1, the margin on each side
  std::int64_t largest_dofs = 0;  ///< DOFs of the largest step window
  double mean_dofs = 0.0;         ///< mean DOFs of the step windows
  /// The largest state set to zero as it left the window, relative to the run's maxima at the time
  /// (max over dropped rows of max(|u|/max|u|, |v|/max|v|, |a|/max|a|)): <= tolerance by
  /// construction; the figure says how much smaller than the tolerance the dropped state was.
  double largest_dropped = 0.0;
};

struct RunSummary {
  RunStatus status = RunStatus::Completed;
  std::int64_t steps = 0;  ///< steps completed
  Maxima maxima;
  SolverStatistics solver;
  WindowSummary window;
  double wall_seconds = 0.0;
};

/// Receives an analysis' results as they are produced.
class ResultSink {
 public:
  virtual ~ResultSink() = default;
  virtual void begin(const RunLayout& layout) = 0;
  /// Static analysis: the deflected track.
  virtual void static_field(const TrackField& field) = 0;
  /// Dynamic analysis: called once per step, in order.
  virtual void step(const StepRecord& record) = 0;
  /// Dynamic analysis: the deflected track every [output] snapshot_interval steps (and at step 0);
  /// never called when the interval is 0. The default ignores snapshots.
  virtual void snapshot(std::int64_t /*step*/, double /*time*/, const TrackField& /*field*/) {}
  virtual void envelopes(const Envelopes& envelopes) = 0;
  virtual void end(const RunSummary& summary) = 0;
};

}  // namespace dati::solver
