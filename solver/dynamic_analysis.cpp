// The dynamic run: the train moving over the track, Newmark in time, the track's effective stiffness
// factorized once, the wheel-rail contacts and the unilateral ballast links of hanging sleepers
// solved exactly at every step on their unknowns. docs/dynamics.md derives the step;
// solver/dynamic_analysis.hpp states the sink protocol.
#include "solver/dynamic_analysis.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <vector>

#include "model/contact.hpp"
#include "model/irregularity.hpp"
#include "model/track_defects.hpp"
#include "model/train.hpp"
#include "model/vehicle.hpp"
#include "model/wheel_defects.hpp"
#include "solver/contact_solver.hpp"
#include "solver/dynamic_system.hpp"
#include "solver/newmark.hpp"

namespace dati::solver {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

/// Accumulates the wall time of one phase into a counter.
class PhaseTimer {
 public:
  PhaseTimer() : last_(Clock::now()) {}
  void lap(double& counter) {
    const Clock::time_point now = Clock::now();
    counter += std::chrono::duration<double>(now - last_).count();
    last_ = now;
  }

 private:
  Clock::time_point last_;
};

/// Max/min over time of every rail node deflection, sleeper and ballast displacement, updated in
/// place (indices and rows allocated once). The windowed step updates the DOFs of its window and
/// folds zero into those that left it (their state is exactly zero from then on).
class EnvelopeTracker {
 public:
  explicit EnvelopeTracker(const model::DofMap& dofs) : dofs_(dofs) {
    const double inf = std::numeric_limits<double>::infinity();
    for (auto* field : {&envelopes_.max, &envelopes_.min}) {
      const double start = field == &envelopes_.max ? -inf : inf;
      field->rail.assign(static_cast<std::size_t>(dofs.rail_nodes()), start);
      field->sleeper.assign(static_cast<std::size_t>(dofs.sleepers()), start);
      field->ballast.assign(static_cast<std::size_t>(dofs.sleepers()), start);
    }
  }
  /// The DOFs in [first, end) take their values from u.
  void update(const double* u, DofIndex first, DofIndex end) { visit(u, first, end); }
  /// The DOFs in [first, end) are zero.
  void fold_zero(DofIndex first, DofIndex end) { visit(nullptr, first, end); }
  const Envelopes& envelopes() const { return envelopes_; }

 private:
  /// Each field's entries whose DOF (ascending in the entry: DofMap numbers along the track) lies
  /// in [first, end) take u's value, or zero for u == nullptr.
  void visit(const double* u, DofIndex first, DofIndex end) {
    if (end <= first) return;
    const auto field = [&](std::int64_t count, auto dof_of, std::vector<double>& max,
                           std::vector<double>& min) {
      const auto entry_at = [&](DofIndex dof) {  // first entry whose DOF is >= dof
        std::int64_t low = 0, high = count;
        while (low < high) {
          const std::int64_t mid = low + (high - low) / 2;
          if (dof_of(mid) < dof) {
            low = mid + 1;
          } else {
            high = mid;
          }
        }
        return low;
      };
      for (std::int64_t k = entry_at(first), stop = entry_at(end); k < stop; ++k) {
        const double value = u != nullptr ? u[dof_of(k)] : 0.0;
        const auto i = static_cast<std::size_t>(k);
        max[i] = std::max(max[i], value);
        min[i] = std::min(min[i], value);
      }
    };
    field(
        dofs_.rail_nodes(), [&](std::int64_t k) { return dofs_.rail_deflection(k); }, envelopes_.max.rail,
        envelopes_.min.rail);
    field(
        dofs_.sleepers(), [&](std::int64_t k) { return dofs_.sleeper(k); }, envelopes_.max.sleeper,
        envelopes_.min.sleeper);
    field(
        dofs_.sleepers(), [&](std::int64_t k) { return dofs_.ballast(k); }, envelopes_.max.ballast,
        envelopes_.min.ballast);
  }
  const model::DofMap& dofs_;
  Envelopes envelopes_;
};

/// A range of DOFs [first, end).
struct DofRange {
  DofIndex first = 0, end = 0;
  DofIndex size() const { return end - first; }
};

/// The windowed step's bookkeeping (docs/dynamics.md section 10): the run's maxima of |u|, |v|, |a|
/// over every DOF and step so far, the rows of the last state above tolerance x those maxima (the
/// active rows), the loads of this step, and from them the window W = active rows and loads widened
/// by bandwidth + margin on each side.
class ActiveWindow {
 public:
  ActiveWindow(DofIndex dofs, DofIndex bandwidth, DofIndex margin, double tolerance)
      : n_(dofs), widen_(bandwidth + margin), tolerance_(tolerance) {}
  /// Scans rows [first, end) of the state (zero outside): raises the maxima to include it, then
  /// sets the active rows to those of the range above tolerance x the maxima.
  void scan(std::span<const double> u, std::span<const double> v, std::span<const double> a, DofIndex first,
            DofIndex end) {
    double mu = max_u_, mv = max_v_, ma = max_a_;
    for (DofIndex r = first; r < end; ++r) {
      const auto i = static_cast<std::size_t>(r);
      mu = std::max(mu, std::abs(u[i]));
      mv = std::max(mv, std::abs(v[i]));
      ma = std::max(ma, std::abs(a[i]));
    }
    max_u_ = mu;
    max_v_ = mv;
    max_a_ = ma;
    const double tu = tolerance_ * mu, tv = tolerance_ * mv, ta = tolerance_ * ma;
    const auto above = [&](DofIndex r) {
      const auto i = static_cast<std::size_t>(r);
      return std::abs(u[i]) > tu || std::abs(v[i]) > tv || std::abs(a[i]) > ta;
    };
    DofIndex low = first, high = end - 1;
    while (low < end && !above(low)) ++low;
    while (high >= low && !above(high)) --high;
    active_first_ = low < end ? low : n_;
    active_last_ = low < end ? high : -1;
  }
  /// A load acts on `dof` this step.
  void include(DofIndex dof) {
    active_first_ = std::min(active_first_, dof);
    active_last_ = std::max(active_last_, dof);
  }
  /// This step's window from the active rows and the loads included since the last scan.
  DofRange window() const {
    if (active_last_ < active_first_) return {};
    return {std::max<DofIndex>(0, active_first_ - widen_), std::min(n_, active_last_ + 1 + widen_)};
  }
  /// Rows [first, end) are about to be set to zero: the largest of them relative to the maxima
  /// (max of |u|/max|u|, |v|/max|v|, |a|/max|a|; <= tolerance, they were scanned below it), also
  /// kept as largest_dropped().
  double drop(std::span<const double> u, std::span<const double> v, std::span<const double> a, DofIndex first,
              DofIndex end) {
    double largest = 0.0;
    const auto relative = [](double value, double max) { return max > 0.0 ? std::abs(value) / max : 0.0; };
    for (DofIndex r = first; r < end; ++r) {
      const auto i = static_cast<std::size_t>(r);
      largest = std::max({largest, relative(u[i], max_u_), relative(v[i], max_v_), relative(a[i], max_a_)});
    }
    largest_dropped_ = std::max(largest_dropped_, largest);
    return largest;
  }
  double largest_dropped() const { return largest_dropped_; }

 private:
  DofIndex n_, widen_;
  double tolerance_;
  double max_u_ = 0.0, max_v_ = 0.0, max_a_ = 0.0;
  DofIndex active_first_ = 0, active_last_ = -1;
  double largest_dropped_ = 0.0;
};

void update_max(ProbeValue& max, const ProbeValue& value) {
  max.displacement = std::max(max.displacement, std::abs(value.displacement));
  max.velocity = std::max(max.velocity, std::abs(value.velocity));
  max.acceleration = std::max(max.acceleration, std::abs(value.acceleration));
}

/// A point probe of the track: sum_k weights[k] * state[dofs[k]] for d, v, a.
struct PointProbe {
  std::array<DofIndex, 4> dofs{};
  std::array<double, 4> weights{};
  int terms = 0;
  ProbeValue read(std::span<const double> u, std::span<const double> v, std::span<const double> a) const {
    ProbeValue value;
    for (int k = 0; k < terms; ++k) {
      const auto dof = static_cast<std::size_t>(dofs[static_cast<std::size_t>(k)]);
      const double w = weights[static_cast<std::size_t>(k)];
      value.displacement += w * u[dof];
      value.velocity += w * v[dof];
      value.acceleration += w * a[dof];
    }
    return value;
  }
};

PointProbe single_dof_probe(DofIndex dof) {
  PointProbe probe;
  probe.dofs[0] = dof;
  probe.weights[0] = 1.0;
  probe.terms = 1;
  return probe;
}

/// The massless rail kink of a wheel (docs/dynamics.md, section 5). A load on a shear-flexible rail
/// kinks the deflection line under it (slope jump f / kappa G A, spread over the contact patch); as
/// the load crosses a rail node the node's material velocity changes by -v f / kappa G A within the
/// patch's passage, which the continuum does with a negligible force (the rail under the patch weighs
/// grams) but a node of mass ~ rho A L could only do with an impulse rho A L v f / kappa G A from the
/// contact (0.29 N s per crossing for the ICE2: a force dip at every node). So the nodes' share of
/// the kink is carried without inertia, like the loaded element's interior:
///   u = u_massive + f sum_n phi_h(x - x_n) e_w(n),
///   phi(d) = L (1 - |d|/L)^2 / (4 kappa G A) for |d| < L (0 beyond),
///   phi_h(d) = (1 / 2h) int_{-h}^{h} phi(d + s) ds    (the patch's mean; phi_h = phi for h = 0),
/// phi continuous with continuous slope except at d = 0, where its slope jumps by exactly the
/// point load's static kink -1 / kappa G A; phi_h is smooth. Only u_massive carries inertia and
/// damping; zero for an Euler-Bernoulli rail.
class KinkShape {
 public:
  KinkShape(double element_length, double shear_compliance, double half)
      : length_(element_length), shear_(shear_compliance), half_(half) {}
  double reach() const { return length_ + half_; }  ///< phi_h = 0 for |d| >= reach
  /// phi_h(d), m/N.
  double value(double d) const {
    if (half_ == 0.0) return phi(d);
    return (antiderivative(d + half_) - antiderivative(d - half_)) / (2.0 * half_);
  }
  /// d phi_h / dd, 1/N (0 at the kink of a point load).
  double slope(double d) const {
    if (half_ == 0.0) return d == 0.0 ? 0.0 : dphi(d);
    return (phi(d + half_) - phi(d - half_)) / (2.0 * half_);
  }

 private:
  double phi(double d) const {
    const double s = 1.0 - std::abs(d) / length_;
    return s > 0.0 ? 0.25 * length_ * shear_ * s * s : 0.0;
  }
  double dphi(double d) const {
    const double s = 1.0 - std::abs(d) / length_;
    return s > 0.0 ? (d > 0.0 ? -0.5 : 0.5) * shear_ * s : 0.0;
  }
  double antiderivative(double d) const {  // int_0^d phi
    const double s = std::max(0.0, 1.0 - std::abs(d) / length_);
    const double magnitude = length_ * length_ * shear_ / 12.0 * (1.0 - s * s * s);
    return d < 0.0 ? -magnitude : magnitude;
  }
  double length_, shear_, half_;
};

struct RailKink {
  static constexpr int kMaxNodes = 4;
  int nodes = 0;
  std::array<DofIndex, kMaxNodes> dofs{};      ///< w of the nodes with phi_h != 0
  std::array<std::int64_t, kMaxNodes> node{};  ///< those rail nodes
  std::array<double, kMaxNodes> shape{};       ///< phi_h(x - x_n), m/N
  std::array<double, kMaxNodes> slope{};       ///< d phi_h / dx, 1/N
};

RailKink rail_kink(const model::Track& track, const KinkShape& shape, double x) {
  RailKink kink;
  const double le = track.element_length();
  const std::int64_t last_node = track.dofs().rail_nodes() - 1;
  const auto first =
      std::max<std::int64_t>(0, static_cast<std::int64_t>(std::ceil((x - shape.reach()) / le)));
  const auto last = std::min(last_node, static_cast<std::int64_t>(std::floor((x + shape.reach()) / le)));
  for (std::int64_t node = first; node <= last && kink.nodes < RailKink::kMaxNodes; ++node) {
    const double d = x - track.rail_node_x(node);
    const double value = shape.value(d);
    if (value == 0.0) continue;
    const auto k = static_cast<std::size_t>(kink.nodes++);
    kink.dofs[k] = track.dofs().rail_deflection(node);
    kink.node[k] = node;
    kink.shape[k] = value;
    kink.slope[k] = shape.slope(d);
  }
  return kink;
}

/// The kink part of the track state as last added to the state vectors: per wheel and node, the
/// DOF, displacement (m) and velocity (m/s).
struct KinkState {
  int nodes = 0;
  std::array<DofIndex, RailKink::kMaxNodes> dofs{};
  std::array<double, RailKink::kMaxNodes> displacement{}, velocity{};
};

/// A wheel's load column in the windowed step: per rail node it touches, the coefficients of the
/// four cached unit responses (UnitResponseCache: e_w, e_theta, M e_w, C e_w) and their window.
struct WheelLoad {
  static constexpr int kMaxNodes = 6;
  int nodes = 0;
  std::array<std::int64_t, kMaxNodes> node{};
  std::array<std::array<double, 4>, kMaxNodes> coefficient{};
  std::array<UnitResponseCache::Window, kMaxNodes> window{};
  std::array<double, 4>& at(std::int64_t n) {
    for (int k = 0; k < nodes; ++k) {
      if (node[static_cast<std::size_t>(k)] == n) return coefficient[static_cast<std::size_t>(k)];
    }
    node[static_cast<std::size_t>(nodes)] = n;
    coefficient[static_cast<std::size_t>(nodes)] = {0.0, 0.0, 0.0, 0.0};
    return coefficient[static_cast<std::size_t>(nodes++)];
  }
  /// Its response at DOF d (m/N).
  double response(DofIndex d) const {
    double value = 0.0;
    for (int k = 0; k < nodes; ++k) {
      const UnitResponseCache::Window& w = window[static_cast<std::size_t>(k)];
      const DofIndex r = d - w.first;
      if (r < 0 || r >= w.size) continue;
      const double* row = w.values + r * 4;
      const std::array<double, 4>& c = coefficient[static_cast<std::size_t>(k)];
      value += c[0] * row[0] + c[1] * row[1] + c[2] * row[2] + c[3] * row[3];
    }
    return value;
  }
};

/// Mean rail deflection over a patch: sum_k weights[k] u[dofs[k]] (the interior term is the caller's).
double patch_mean(const model::RailPatch& patch, std::span<const double> u) {
  double w = 0.0;
  for (int k = 0; k < patch.terms; ++k) {
    w += patch.weights[static_cast<std::size_t>(k)] *
         u[static_cast<std::size_t>(patch.dofs[static_cast<std::size_t>(k)])];
  }
  return w;
}

/// start = static, half cars: each wheel on the statically deflected rail (the mean deflection over
/// its contact patch, interior included) plus the rail and wheel irregularities plus the static
/// compression delta0 = phi^-1(P); the car bodies in static equilibrium on those wheel heights.
/// Velocities and accelerations stay zero (static equilibrium: M a = F - K u = 0).
void set_static_start(const model::TrainModel& train, const model::ContactLaw& law,
                      const model::IrregularityProfile& profile,
                      const model::WheelDefectProfile& wheel_defects, std::span<const double> wheel_x,
                      std::span<const model::RailPatch> patches, std::span<const double> static_u,
                      VehicleStepper& vehicles, std::span<double> delta, std::span<double> force) {
  std::vector<double> wheel_z(train.wheels.size());
  for (std::size_t j = 0; j < train.wheels.size(); ++j) {
    const double load = train.wheels[j].static_load;
    const double rail = patch_mean(patches[j], static_u) + patches[j].interior_compliance * load;
    delta[j] = law.compression(load);
    force[j] = load;
    wheel_z[j] = rail + profile.elevation(wheel_x[j]) + wheel_defects.elevation(j, wheel_x[j]) + delta[j];
  }
  for (int v = 0; v < train.vehicles; ++v) {
    std::array<double, 4> z{};
    for (std::size_t axle = 0; axle < 4; ++axle) z[axle] = wheel_z[static_cast<std::size_t>(4 * v) + axle];
    const model::HalfCarVector q = model::static_state(train.car, z);
    std::copy(q.data(), q.data() + model::kHalfCarDofs,
              vehicles.displacement().begin() + static_cast<std::ptrdiff_t>(model::kHalfCarDofs * v));
  }
}

/// start = rest, half cars: the unstrained car touching the undeformed rail (delta = 0, f = 0),
/// gravity on; the consistent acceleration M^-1 (F_gravity - K q) is g on every translational DOF.
void set_rest_start(const model::TrainModel& train, const model::IrregularityProfile& profile,
                    const model::WheelDefectProfile& wheel_defects, std::span<const double> wheel_x,
                    VehicleStepper& vehicles) {
  for (int v = 0; v < train.vehicles; ++v) {
    std::array<double, 4> z{};
    for (std::size_t axle = 0; axle < 4; ++axle) {
      const std::size_t j = static_cast<std::size_t>(4 * v) + axle;
      z[axle] = profile.elevation(wheel_x[j]) + wheel_defects.elevation(j, wheel_x[j]);
    }
    const model::HalfCarVector q = model::unstrained_state(train.car, z);
    const model::HalfCarVector a = train.car.mass.diagonal().cwiseInverse().cwiseProduct(
        train.car.gravity_load - train.car.stiffness * q);
    const auto offset = static_cast<std::ptrdiff_t>(model::kHalfCarDofs * v);
    std::copy(q.data(), q.data() + model::kHalfCarDofs, vehicles.displacement().begin() + offset);
    std::copy(a.data(), a.data() + model::kHalfCarDofs, vehicles.acceleration().begin() + offset);
  }
}

RunLayout make_layout(const model::Track& track, const model::TrainModel& train, double dt,
                      std::int64_t steps) {
  const model::DofMap& dofs = track.dofs();
  RunLayout layout;
  layout.analysis = model::AnalysisType::Dynamic;
  layout.dofs = dofs.size();
  for (std::int64_t node = 0; node < dofs.rail_nodes(); ++node)
    layout.rail_node_x.push_back(track.rail_node_x(node));
  for (std::int64_t i = 0; i < dofs.sleepers(); ++i) layout.sleeper_x.push_back(track.sleeper_x(i));
  layout.wheels = static_cast<int>(train.wheels.size());
  layout.vehicle_dofs = train.dofs();
  layout.vehicle_dof_names = train.dof_names();
  layout.probe_sleeper = track.middle_sleeper();
  layout.probe_midspan_x = track.sleeper_x(layout.probe_sleeper) + 0.5 * track.sleeper_spacing();
  layout.time_step = dt;
  layout.steps = steps;
  double load_sum = 0.0;
  for (const model::Wheel& wheel : train.wheels) load_sum += wheel.static_load;
  layout.static_wheel_load = train.wheels.empty() ? 0.0 : load_sum / static_cast<double>(train.wheels.size());
  return layout;
}

/// The paper's four probes (results.hpp order): rail at mid-bay after the middle sleeper
/// (interpolated), rail over it, the sleeper, its ballast.
std::array<PointProbe, kProbeCount> make_probes(const model::Track& track, const RunLayout& layout) {
  const model::DofMap& dofs = track.dofs();
  std::array<PointProbe, kProbeCount> probes;
  const model::RailPoint mid = track.rail_point(layout.probe_midspan_x);
  PointProbe& midspan = probes[static_cast<std::size_t>(Probe::RailMidspan)];
  for (std::size_t k = 0; k < 4; ++k) {
    if (mid.weights[k] == 0.0) continue;
    midspan.dofs[static_cast<std::size_t>(midspan.terms)] = mid.dofs[k];
    midspan.weights[static_cast<std::size_t>(midspan.terms)] = mid.weights[k];
    ++midspan.terms;
  }
  probes[static_cast<std::size_t>(Probe::RailSupport)] =
      single_dof_probe(dofs.rail_deflection(dofs.rail_node_of_sleeper(layout.probe_sleeper)));
  probes[static_cast<std::size_t>(Probe::Sleeper)] = single_dof_probe(dofs.sleeper(layout.probe_sleeper));
  probes[static_cast<std::size_t>(Probe::Ballast)] = single_dof_probe(dofs.ballast(layout.probe_sleeper));
  return probes;
}

std::string describe_time(std::int64_t step, double time) {
  std::ostringstream text;
  text << "step " << step << " (t = " << time << " s)";
  return text.str();
}

}  // namespace

double contact_patch_half_length(const model::Config& config, const model::Track& track) {
  const std::vector<model::Wheel> wheels = model::train_wheels(config.vehicle);
  double load = 0.0;
  for (const model::Wheel& wheel : wheels) load += wheel.static_load;
  if (!wheels.empty()) load /= static_cast<double>(wheels.size());
  const double length = model::contact_patch_length(config.contact, load);
  if (length > track.element_length()) {
    std::ostringstream message;
    message << "contact.patch_length = " << length << " m" << (config.contact.patch_length ? "" : " (auto)")
            << " exceeds the rail element length " << track.element_length()
            << " m (track.sleeper_spacing / track.elements_per_bay): use fewer elements per bay or a shorter "
               "contact.patch_length";
    throw std::invalid_argument(message.str());
  }
  return 0.5 * length;
}

RunSummary run_dynamic_analysis(const model::Config& config, const model::Track& track, LinearSolver& solver,
                                ResultSink& sink, const RunControl& control) {
  DynamicTimings timings;
  return run_dynamic_analysis(config, track, solver, sink, control, timings);
}

RunSummary run_dynamic_analysis(const model::Config& config, const model::Track& track, LinearSolver& solver,
                                ResultSink& sink, const RunControl& control, DynamicTimings& timings) {
  const Clock::time_point run_start = Clock::now();
  timings = DynamicTimings{};

  // ---- Set up: train, motion, contact law and patch, irregularities and wheel defects, integrator.
  const model::TrainModel train = model::make_train(config.vehicle);
  const model::TrainMotion motion = model::train_motion(config, train.wheels);
  const model::ContactLaw law = model::make_contact_law(config.contact);
  const model::IrregularityProfile profile = model::make_irregularity_profile(config.irregularities);
  const model::WheelDefectProfile wheel_defects = model::make_wheel_defect_profile(
      config.wheel_defects, train.wheels.size(), config.contact.wheel_radius);
  const double half_patch = contact_patch_half_length(config, track);
  const Newmark newmark(config.time.step, config.time.newmark_beta, config.time.newmark_gamma);
  const double dt = newmark.time_step();
  const auto steps = static_cast<std::int64_t>(std::floor(motion.duration / dt + 1e-9));
  const bool half_car = train.vehicles > 0;
  const auto wheel_count = train.wheels.size();
  const model::DofMap& dofs = track.dofs();
  const double speed = motion.speed;
  const std::vector<model::UnilateralSupport> links = track.unilateral_supports();
  const std::size_t link_count = links.size();
  // Unknowns of the per-step unilateral problem: the wheels (half cars only), then the links.
  const std::size_t wheel_unknowns = half_car ? wheel_count : 0;
  const std::size_t unknowns = wheel_unknowns + link_count;

  std::vector<double> wheel_x(wheel_count), static_load(wheel_count);
  const auto place_wheels = [&](double t) {
    for (std::size_t j = 0; j < wheel_count; ++j) {
      wheel_x[j] = motion.leading_start - train.wheels[j].offset + motion.speed * t;
    }
  };
  for (std::size_t j = 0; j < wheel_count; ++j) static_load[j] = train.wheels[j].static_load;
  place_wheels(0.0);
  std::vector<model::RailPatch> patches(wheel_count);
  for (std::size_t j = 0; j < wheel_count; ++j) patches[j] = track.rail_patch(wheel_x[j], half_patch);

  // ---- Static start: K u0 = sum_j B_j P_j with the links' static forces (factorization of K alone).
  StaticTrackState static_state;
  if (config.analysis.start == model::StartState::Static) {
    const Clock::time_point start = Clock::now();
    static_state = static_track_state(track, solver, patches, static_load, links);
    timings.factorize_seconds += seconds_since(start);
  }

  // ---- The two linear halves; the track's effective stiffness is factorized here, once.
  const Clock::time_point factorize_start = Clock::now();
  // The windowed step (solver.window_tolerance > 0): the unknowns' unit responses come from
  // UnitResponseCache, solved once per rail node the wheels reach and kept on their windows, so
  // that each step solves the free column alone; 0: every step solves 1 + unknowns columns.
  // The step is also windowed in space: each step solves and updates only the DOF window W around
  // the train and its wake (ActiveWindow), widened by the measured reach of K^-1.
  const double tolerance = config.solver.window_tolerance;
  const bool windowed = tolerance > 0.0;
  // A static start's displacement becomes the stepper's (moved: the track's state is held once).
  TrackStepper track_stepper(track, solver, newmark, windowed ? 0 : static_cast<int>(unknowns),
                             std::move(static_state.displacement));
  timings.factorize_seconds += seconds_since(factorize_start);
  const DofIndex reach =
      windowed ? response_reach(track, solver, tolerance,
                                wheel_x.empty()
                                    ? dofs.rail_nodes() / 2
                                    : static_cast<std::int64_t>(wheel_x.front() / track.element_length()))
               : 0;
  timings.window_reach = reach;
  VehicleStepper vehicles(train, newmark);
  std::optional<UnitResponseCache> responses;
  if (windowed && unknowns > 0) {
    responses.emplace(track, solver, track_stepper.mass_and_damping(), tolerance,
                      static_cast<int>(std::max<std::size_t>(64, 8 * wheel_count + 8)), reach);
    for (const model::UnilateralSupport& link : links)
      responses->add_link(link.sleeper_dof, link.ballast_dof);
  }
  std::vector<WheelLoad> wheel_loads(wheel_unknowns);
  ContactSolver contact(static_cast<int>(unknowns));
  for (std::size_t i = 0; i < wheel_unknowns; ++i)
    contact.law(static_cast<int>(i)) = UnilateralLaw::from(law);

  // Unilateral state: compressions delta (m; a link's: its opening z_s - z_b - gap) and forces f
  // (N; a wheel's on the rail downward, on the wheel up; a link's in compression). The wheel forces
  // of the record: the contact forces, or the moving forces' constant loads.
  std::vector<double> delta(unknowns, 0.0), force(unknowns, 0.0);
  std::vector<double> wheel_force(wheel_count, 0.0), previous_wheel_force(wheel_count, 0.0);
  std::vector<double> delta_free(unknowns, 0.0), compliance(unknowns * unknowns, 0.0);
  // Rail deflection at each contact patch: B_j u + c_j f_j (the mean over the patch).
  std::vector<double> rail_at_wheel(wheel_count, 0.0);
  const auto update_rail_at_wheels = [&]() {
    const auto u = track_stepper.displacement();
    for (std::size_t j = 0; j < wheel_count; ++j) {
      rail_at_wheel[j] = patch_mean(patches[j], u) + patches[j].interior_compliance * wheel_force[j];
    }
  };

  // ---- Initial state.
  if (config.analysis.start == model::StartState::Static) {
    if (half_car) {
      set_static_start(train, law, profile, wheel_defects, wheel_x, patches, track_stepper.displacement(),
                       vehicles, std::span<double>(delta).first(wheel_count),
                       std::span<double>(force).first(wheel_count));
    }
    for (std::size_t l = 0; l < link_count; ++l) force[wheel_unknowns + l] = static_state.link_forces[l];
  } else if (half_car) {
    set_rest_start(train, profile, wheel_defects, wheel_x, vehicles);
  }
  const auto gather_wheel_forces = [&]() {
    for (std::size_t j = 0; j < wheel_count; ++j) wheel_force[j] = half_car ? force[j] : static_load[j];
  };
  gather_wheel_forces();
  for (std::size_t l = 0; l < link_count; ++l) {
    const model::UnilateralSupport& link = links[l];
    const auto u = track_stepper.displacement();
    delta[wheel_unknowns + l] = u[static_cast<std::size_t>(link.sleeper_dof)] -
                                u[static_cast<std::size_t>(link.ballast_dof)] - link.gap;
  }
  update_rail_at_wheels();

  // ---- Layout, probes, envelopes, snapshots.
  const RunLayout layout = make_layout(track, train, dt, steps);
  const std::array<PointProbe, kProbeCount> probes = make_probes(track, layout);
  std::ptrdiff_t probe_link = -1;  // the link under the probe sleeper, if it is hanging
  for (std::size_t l = 0; l < link_count; ++l) {
    if (links[l].sleeper == layout.probe_sleeper) probe_link = static_cast<std::ptrdiff_t>(l);
  }
  EnvelopeTracker envelopes(dofs);
  const std::int64_t snapshot_interval = std::max<std::int64_t>(0, config.output.snapshot_interval);
  TrackField snapshot;
  if (snapshot_interval > 0) {
    snapshot.rail.assign(static_cast<std::size_t>(dofs.rail_nodes()), 0.0);
    snapshot.sleeper.assign(static_cast<std::size_t>(dofs.sleepers()), 0.0);
    snapshot.ballast.assign(static_cast<std::size_t>(dofs.sleepers()), 0.0);
  }
  RunSummary summary;
  Maxima& maxima = summary.maxima;
  maxima.wheel_rail_force_max = -std::numeric_limits<double>::infinity();
  maxima.wheel_rail_force_min = std::numeric_limits<double>::infinity();

  StepRecord record;
  record.wheel_position = wheel_x;
  record.contact_force = wheel_force;
  record.rail_deflection_at_wheel = rail_at_wheel;
  record.vehicle_displacement = vehicles.displacement();
  record.vehicle_velocity = vehicles.velocity();
  record.vehicle_acceleration = vehicles.acceleration();
  // The DOFs whose state may be non-zero after the last step (the windowed step's W; everything
  // otherwise): the envelopes are updated there and are zero elsewhere.
  DofRange live{0, dofs.size()};
  const auto emit = [&](std::int64_t step, double time) {
    const auto u = track_stepper.displacement(), v = track_stepper.velocity(),
               a = track_stepper.acceleration();
    record.step = step;
    record.time = time;
    for (int k = 0; k < kProbeCount; ++k) {
      record.probe[k] = probes[static_cast<std::size_t>(k)].read(u, v, a);
      update_max(maxima.probe[k], record.probe[k]);
    }
    record.pad_force = track.pad_force(layout.probe_sleeper, u.data(), v.data());
    record.ballast_force = probe_link >= 0 ? force[wheel_unknowns + static_cast<std::size_t>(probe_link)]
                                           : track.ballast_force(layout.probe_sleeper, u.data(), v.data());
    maxima.rail_sleeper_force = std::max(maxima.rail_sleeper_force, std::abs(record.pad_force));
    maxima.sleeper_ballast_force = std::max(maxima.sleeper_ballast_force, std::abs(record.ballast_force));
    for (double f : wheel_force) {
      maxima.wheel_rail_force_max = std::max(maxima.wheel_rail_force_max, f);
      maxima.wheel_rail_force_min = std::min(maxima.wheel_rail_force_min, f);
    }
    envelopes.update(u.data(), live.first, live.end);
    sink.step(record);
    if (snapshot_interval > 0 && step % snapshot_interval == 0) {
      for (std::int64_t node = 0; node < dofs.rail_nodes(); ++node)
        snapshot.rail[static_cast<std::size_t>(node)] =
            u[static_cast<std::size_t>(dofs.rail_deflection(node))];
      for (std::int64_t i = 0; i < dofs.sleepers(); ++i) {
        snapshot.sleeper[static_cast<std::size_t>(i)] = u[static_cast<std::size_t>(dofs.sleeper(i))];
        snapshot.ballast[static_cast<std::size_t>(i)] = u[static_cast<std::size_t>(dofs.ballast(i))];
      }
      sink.snapshot(step, time, snapshot);
    }
  };
  // The windowed step's figures (summary.window), kept up to date by the time loop.
  summary.window.windowed = config.solver.window_tolerance > 0.0;
  if (summary.window.windowed) {
    summary.window.tolerance = config.solver.window_tolerance;
    summary.window.reach_dofs = reach;
  }
  double window_dofs_sum = 0.0;
  std::int64_t window_steps = 0;
  const auto finish = [&](RunStatus status, std::int64_t steps_done) {
    if (window_steps > 0) summary.window.mean_dofs = window_dofs_sum / static_cast<double>(window_steps);
    timings.largest_step_window = summary.window.largest_dofs;
    timings.mean_step_window = summary.window.mean_dofs;
    summary.status = status;
    summary.steps = steps_done;
    summary.solver = solver.statistics();
    if (steps_done == 0 && !(maxima.wheel_rail_force_max > -std::numeric_limits<double>::infinity())) {
      maxima.wheel_rail_force_max = maxima.wheel_rail_force_min = 0.0;
    }
    sink.envelopes(envelopes.envelopes());
    summary.wall_seconds = seconds_since(run_start);
    sink.end(summary);
  };
  const auto fail = [&](std::int64_t step, double time, const std::string& what) {
    finish(RunStatus::Failed, step - 1);
    throw NumericalFailure(what, step, time);
  };

  // ---- The rail kinks. The state vectors hold the total track state between steps; only its
  // massive part (total minus the kinks) enters the Newmark predictors and update.
  const model::BeamSection& rail = track.rail_section();
  const KinkShape kink_shape(track.element_length(), rail.shear_flexibility / rail.bending_stiffness,
                             half_patch);
  std::vector<RailKink> kinks(wheel_count);
  std::vector<KinkState> kink_state(wheel_count);
  const auto compute_kinks = [&]() {  // kink_state := the kinks of `kinks` under wheel_force
    for (std::size_t j = 0; j < wheel_count; ++j) {
      KinkState& state = kink_state[j];
      const RailKink& kink = kinks[j];
      state.nodes = kink.nodes;
      const double rate = (wheel_force[j] - previous_wheel_force[j]) / dt;
      for (std::size_t k = 0; k < static_cast<std::size_t>(kink.nodes); ++k) {
        state.dofs[k] = kink.dofs[k];
        state.displacement[k] = kink.shape[k] * wheel_force[j];
        state.velocity[k] = speed * kink.slope[k] * wheel_force[j] + kink.shape[k] * rate;
      }
    }
  };
  const auto apply_kinks = [&](double sign) {  // state += sign * kink_state
    const auto u = track_stepper.displacement();
    const auto v = track_stepper.velocity();
    for (const KinkState& state : kink_state) {
      for (std::size_t k = 0; k < static_cast<std::size_t>(state.nodes); ++k) {
        u[static_cast<std::size_t>(state.dofs[k])] += sign * state.displacement[k];
        v[static_cast<std::size_t>(state.dofs[k])] += sign * state.velocity[k];
      }
    }
  };
  for (std::size_t j = 0; j < wheel_count; ++j) kinks[j] = rail_kink(track, kink_shape, wheel_x[j]);
  // The initial state is total (a static start is at rest: zero total velocity); its kink is that of
  // the initial forces, moving with the train (previous force = initial force: no rate).
  previous_wheel_force = wheel_force;
  compute_kinks();

  sink.begin(layout);
  emit(0, 0.0);
  timings.setup_seconds = seconds_since(run_start);

  // ---- Time loop.
  apply_kinks(-1.0);
  track_stepper.prepare();  // the first right-hand side from the massive state
  apply_kinks(1.0);
  const DofIndex bandwidth = track_stepper.bandwidth();
  ActiveWindow active(dofs.size(), bandwidth, reach, tolerance);
  if (windowed) {
    active.scan(track_stepper.displacement(), track_stepper.velocity(), track_stepper.acceleration(), 0,
                dofs.size());
  }
  DofRange rhs_live{0, dofs.size()};  // the right-hand side is zero outside (windowed step)
  DofRange window{0, dofs.size()};    // this step's W
  PhaseTimer timer;
  std::int64_t step = 0;
  RunStatus status = RunStatus::Completed;
  const double a0 = newmark.a0(), a1 = newmark.a1(), a4 = newmark.a4(), a5 = newmark.a5();
  while (step < steps) {
    ++step;
    const double time = static_cast<double>(step) * dt;
    place_wheels(time);
    previous_wheel_force = wheel_force;

    // Right-hand sides: the track's free response (built by the previous advance, or by prepare()
    // before the first step), then per wheel its patch load with its kink's inertia and damping
    // (column 1 + j for a half car, column 0 scaled by the load for moving forces), per link its pair
    // load (column 1 + wheel_unknowns + l: -1 on z_s, +1 on z_b). In the windowed step there are no
    // unknowns' columns: their loads are combinations of cached unit responses (WheelLoad).
    RhsMatrix& rhs = track_stepper.rhs();
    for (std::size_t j = 0; j < wheel_count; ++j) {
      patches[j] = track.rail_patch(wheel_x[j], half_patch);
      kinks[j] = rail_kink(track, kink_shape, wheel_x[j]);
    }
    if (windowed) {
      // W from the active rows of the last state and this step's loads; what lies outside W is
      // dropped (it is below tolerance): state and right-hand side rows set to zero.
      for (std::size_t j = 0; j < wheel_count; ++j) {
        for (int k = 0; k < patches[j].terms; ++k)
          active.include(patches[j].dofs[static_cast<std::size_t>(k)]);
        for (int k = 0; k < kinks[j].nodes; ++k) active.include(kinks[j].dofs[static_cast<std::size_t>(k)]);
      }
      window = active.window();
      {
        const auto u = track_stepper.displacement(), v = track_stepper.velocity(),
                   a = track_stepper.acceleration();
        active.drop(u, v, a, live.first, std::min(live.end, window.first));
        active.drop(u, v, a, std::max(live.first, window.end), live.end);
      }
      track_stepper.clear_rows(rhs_live.first, std::min(rhs_live.end, window.first));
      track_stepper.clear_rows(std::max(rhs_live.first, window.end), rhs_live.end);
      envelopes.fold_zero(live.first, std::min(live.end, window.first));
      envelopes.fold_zero(std::max(live.first, window.end), live.end);
      window_dofs_sum += static_cast<double>(window.size());
      ++window_steps;
      summary.window.largest_dofs = std::max<std::int64_t>(summary.window.largest_dofs, window.size());
      summary.window.largest_dropped = active.largest_dropped();
    }
    for (std::size_t j = 0; j < wheel_count; ++j) {
      const model::RailPatch& p = patches[j];
      const RailKink& kink = kinks[j];
      if (windowed && half_car) {
        // Its load column as a combination of cached unit responses (patch: e_w, e_theta; kink: the
        // mass and damping columns below), with their windows.
        WheelLoad& load = wheel_loads[j];
        load.nodes = 0;
        for (int k = 0; k < p.terms; ++k) {
          const std::int64_t node = p.first_element + k / 2;
          load.at(node)[static_cast<std::size_t>(k % 2)] += p.weights[static_cast<std::size_t>(k)];
        }
        for (std::size_t k = 0; k < static_cast<std::size_t>(kink.nodes); ++k) {
          std::array<double, 4>& c = load.at(kink.node[k]);
          c[2] += a0 * kink.shape[k];
          c[3] += (a1 - 1.0 / dt) * kink.shape[k] - speed * kink.slope[k];
        }
        for (int k = 0; k < load.nodes; ++k)
          load.window[static_cast<std::size_t>(k)] =
              responses->node(load.node[static_cast<std::size_t>(k)], step);
      } else {
        const Eigen::Index column = half_car ? static_cast<Eigen::Index>(1 + j) : 0;
        const double scale = half_car ? 1.0 : static_load[j];
        for (int k = 0; k < p.terms; ++k) {
          rhs(p.dofs[static_cast<std::size_t>(k)], column) += p.weights[static_cast<std::size_t>(k)] * scale;
        }
        // The kink phi f with velocity v phi' f + phi (f - f_n) / dt is not the massive part's:
        // K^ u = ... + [a0 phi M + ((a1 - 1/dt) phi - v phi') C] f + phi f_n / dt C on its DOFs.
        for (std::size_t k = 0; k < static_cast<std::size_t>(kink.nodes); ++k) {
          const double phi = kink.shape[k];
          track_stepper.add_mass_damping_column(kink.dofs[k], a0 * phi * scale,
                                                ((a1 - 1.0 / dt) * phi - speed * kink.slope[k]) * scale,
                                                static_cast<int>(column));
        }
      }
      for (std::size_t k = 0; k < static_cast<std::size_t>(kink.nodes); ++k) {
        track_stepper.add_mass_damping_column(kink.dofs[k], 0.0, kink.shape[k] * previous_wheel_force[j] / dt,
                                              0);
      }
    }
    if (!windowed) {
      for (std::size_t l = 0; l < link_count; ++l) {
        const auto column = static_cast<Eigen::Index>(1 + wheel_unknowns + l);
        rhs(links[l].sleeper_dof, column) -= 1.0;
        rhs(links[l].ballast_dof, column) += 1.0;
      }
    }
    timer.lap(timings.rhs_seconds);

    if (!windowed) {
      track_stepper.solve();
    } else if (window.size() > 0) {
      track_stepper.solve_window(window.first, window.end);
    }
    timer.lap(timings.solve_seconds);

    if (unknowns > 0) {
      // delta = delta_free - A f. A wheel's compression: wheel - rail (patch mean) - irregularities;
      // a link's: its opening z_s - z_b - gap. A_ik = o_i G_k: o_i = B_i (wheel) or -(e_zs - e_zb)
      // (link), G_k the response to unknown k's unit load; plus the cars' wheel compliance.
      if (half_car) vehicles.prepare();
      const RhsMatrix& solved = track_stepper.rhs();
      // Unknown k's unit response at DOF d: column 1 + k of the solve, or the cached responses.
      const auto response = [&](std::size_t k, DofIndex d) {
        if (k < wheel_unknowns) return wheel_loads[k].response(d);
        return responses->link(k - wheel_unknowns).at(d, 0);
      };
      const auto observe_response = [&](std::size_t i, std::size_t k) {
        if (i < wheel_unknowns) {
          const model::RailPatch& p = patches[i];
          double w = 0.0;
          for (int m = 0; m < p.terms; ++m)
            w += p.weights[static_cast<std::size_t>(m)] * response(k, p.dofs[static_cast<std::size_t>(m)]);
          return w;
        }
        const model::UnilateralSupport& link = links[i - wheel_unknowns];
        return -(response(k, link.sleeper_dof) - response(k, link.ballast_dof));
      };
      const auto observe = [&](std::size_t i, Eigen::Index column) {
        if (windowed && column > 0) return observe_response(i, static_cast<std::size_t>(column - 1));
        if (i < wheel_unknowns) {
          const model::RailPatch& p = patches[i];
          double w = 0.0;
          for (int k = 0; k < p.terms; ++k)
            w += p.weights[static_cast<std::size_t>(k)] * solved(p.dofs[static_cast<std::size_t>(k)], column);
          return w;
        }
        const model::UnilateralSupport& link = links[i - wheel_unknowns];
        return -(solved(link.sleeper_dof, column) - solved(link.ballast_dof, column));
      };
      for (std::size_t i = 0; i < unknowns; ++i) {
        if (i < wheel_unknowns) {
          delta_free[i] = vehicles.free_wheel_displacement(static_cast<int>(i)) - observe(i, 0) -
                          profile.elevation(wheel_x[i]) - wheel_defects.elevation(i, wheel_x[i]);
        } else {
          delta_free[i] = -observe(i, 0) - links[i - wheel_unknowns].gap;
        }
        for (std::size_t k = 0; k < unknowns; ++k) {
          double a = observe(i, static_cast<Eigen::Index>(1 + k));
          if (i == k && i < wheel_unknowns) a += patches[i].interior_compliance;
          if (i < wheel_unknowns && k < wheel_unknowns)
            a += vehicles.wheel_compliance(static_cast<int>(i), static_cast<int>(k));
          compliance[i * unknowns + k] = a;
        }
      }
      // Each link's law in this step: its spring, and its dashpot if it was closed at t_n (Newmark's
      // velocity of the opening, f = K o + C o' = (K + a1 C) o - C (a1 o_n + a4 o'_n + a5 o''_n),
      // clipped at zero); a link that was open closes as a spring (its dashpot acts from the next step).
      {
        const auto u = track_stepper.displacement(), v = track_stepper.velocity(),
                   a = track_stepper.acceleration();
        for (std::size_t l = 0; l < link_count; ++l) {
          const model::UnilateralSupport& link = links[l];
          const auto s = static_cast<std::size_t>(link.sleeper_dof),
                     b = static_cast<std::size_t>(link.ballast_dof);
          const double opening = u[s] - u[b] - link.gap;
          UnilateralLaw& link_law = contact.law(static_cast<int>(wheel_unknowns + l));
          link_law.kind = UnilateralLaw::Kind::Linear;
          if (opening > 0.0 && link.damping > 0.0) {
            link_law.coefficient = link.stiffness + a1 * link.damping;
            link_law.offset = link.damping * (a1 * opening + a4 * (v[s] - v[b]) + a5 * (a[s] - a[b]));
          } else {
            link_law.coefficient = link.stiffness;
            link_law.offset = 0.0;
          }
        }
      }
      ContactSolution solution;
      try {
        solution = contact.solve(compliance.data(), delta_free.data(), delta.data(), force.data());
      } catch (const std::runtime_error& e) {
        fail(step, time, describe_time(step, time) + ": " + e.what());
      }
      timings.contact_iterations += solution.iterations;
      timings.max_contact_iterations = std::max(timings.max_contact_iterations, solution.iterations);
      timings.max_contact_residual = std::max(timings.max_contact_residual, solution.relative_residual);
      if (!solution.converged || !std::isfinite(solution.relative_residual)) {
        // Name the unknown with the largest residual (allocating is fine on this way out).
        std::vector<double> residual(unknowns);
        contact.residual(compliance.data(), delta_free.data(), delta.data(), residual.data());
        std::size_t worst = 0;
        for (std::size_t i = 1; i < unknowns; ++i) {
          if (!(std::abs(residual[i]) <= std::abs(residual[worst]))) worst = i;
        }
        std::ostringstream what;
        what << "contact equations not converged at " << describe_time(step, time) << ": relative residual "
             << solution.relative_residual << " after " << solution.iterations
             << " Newton iterations (required " << ContactSolverOptions{}.required_residual << "); worst at ";
        if (worst < wheel_unknowns) {
          const model::Wheel& wheel = train.wheels[worst];
          what << "wheel " << worst << " (vehicle " << wheel.vehicle << " wheelset " << wheel.axle + 1
               << ", x = " << wheel_x[worst] << " m, compression " << delta[worst] << " m)";
        } else {
          what << "the ballast link of hanging sleeper " << links[worst - wheel_unknowns].sleeper
               << " (opening " << delta[worst] << " m)";
        }
        fail(step, time, what.str());
      }
      for (std::size_t j = 0; j < wheel_unknowns; ++j)
        timings.wheel_steps_without_contact += force[j] == 0.0 ? 1 : 0;
      timer.lap(timings.contact_seconds);
      if (half_car && !vehicles.advance(force.data())) {
        const int dof = vehicles.first_non_finite();
        fail(step, time, "non-finite state at " + describe_time(step, time) + ": " + train.dof_name(dof));
      }
    }
    gather_wheel_forces();
    // The Newmark update acts on the massive part: remove the old kink from the state and the new
    // one from the solution, update, then add the new kink.
    apply_kinks(-1.0);
    {
      RhsMatrix& solved = track_stepper.rhs();
      if (windowed) {
        // u_{n+1} = u_free + sum_k f_k G_k over the responses' windows.
        double* column = solved.data();  // one column
        for (std::size_t k = 0; k < wheel_unknowns; ++k) {
          const double f = force[k];
          if (f == 0.0) continue;
          const WheelLoad& load = wheel_loads[k];
          for (int m = 0; m < load.nodes; ++m) {
            const UnitResponseCache::Window& w = load.window[static_cast<std::size_t>(m)];
            const std::array<double, 4>& c = load.coefficient[static_cast<std::size_t>(m)];
            const double c0 = f * c[0], c1 = f * c[1], c2 = f * c[2], c3 = f * c[3];
            const DofIndex begin = std::max<DofIndex>(0, window.first - w.first),
                           stop = std::min(w.size, window.end - w.first);
            for (DofIndex r = begin; r < stop; ++r) {
              const double* row = w.values + r * 4;
              column[w.first + r] += c0 * row[0] + c1 * row[1] + c2 * row[2] + c3 * row[3];
            }
          }
        }
        for (std::size_t l = 0; l < link_count; ++l) {
          const double g = force[wheel_unknowns + l];
          if (g == 0.0) continue;
          const UnitResponseCache::Window w = responses->link(l);
          const DofIndex begin = std::max<DofIndex>(0, window.first - w.first),
                         stop = std::min(w.size, window.end - w.first);
          for (DofIndex r = begin; r < stop; ++r) column[w.first + r] += g * w.values[r];
        }
      }
      for (std::size_t j = 0; j < wheel_count; ++j) {
        for (std::size_t k = 0; k < static_cast<std::size_t>(kinks[j].nodes); ++k)
          solved(kinks[j].dofs[k], 0) -= kinks[j].shape[k] * wheel_force[j];
      }
    }
    bool finite = true;
    if (!windowed) {
      finite = track_stepper.advance(unknowns > 0 ? force.data() : nullptr);
    } else {
      // The state and solution are zero outside W: the pass over W +- bandwidth updates W and builds
      // the next right-hand side, which reaches bandwidth beyond W.
      rhs_live = {std::max<DofIndex>(0, window.first - bandwidth),
                  std::min(dofs.size(), window.end + bandwidth)};
      finite = track_stepper.advance_range(nullptr, rhs_live.first, rhs_live.end);
    }
    compute_kinks();
    apply_kinks(1.0);
    if (windowed) {
      live = window;
      active.scan(track_stepper.displacement(), track_stepper.velocity(), track_stepper.acceleration(),
                  window.first, window.end);
    }
    if (!finite) {
      const DofIndex dof = track_stepper.first_non_finite();
      fail(step, time,
           "non-finite state at " + describe_time(step, time) + ": " +
               dofs.describe(dof, track.sleeper_spacing()));
    }
    update_rail_at_wheels();
    timer.lap(timings.update_seconds);

    emit(step, time);
    timer.lap(timings.output_seconds);
    if (control.progress) control.progress(step, steps);
    if (control.stop_requested != nullptr && control.stop_requested->load()) {
      status = step < steps ? RunStatus::Interrupted : RunStatus::Completed;
      break;
    }
  }
  timings.steps = step;
  if (responses) {
    timings.response_fills = responses->fills();
    timings.largest_window = responses->largest_window();
  }
  finish(status, step);
  return summary;
}

}  // namespace dati::solver
