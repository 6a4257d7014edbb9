#include "solver/dynamics/track_solve.hpp"

#include <algorithm>

#include "solver/cpu_clones.hpp"

namespace dati::solver {

namespace {

/// The full step: the unknowns' unit loads are columns 1.. of the right-hand side.
class FullTrackSolve final : public TrackSolve {
 public:
  explicit FullTrackSolve(DynamicRun& run) : run_(run), track_(run.track_stepper()) {}
  void begin() override {}
  void open_window() override {}
  void add_unknown_wheel(std::size_t j, std::int64_t /*step*/) override {
    run_.add_wheel_column(j, static_cast<int>(1 + j), 1.0);
  }
  void add_link_loads() override {
    RhsMatrix& rhs = track_.rhs();
    const RunPlan& plan = run_.plan();
    for (std::size_t l = 0; l < plan.links.size(); ++l) {
      const auto column = static_cast<Eigen::Index>(1 + plan.wheel_unknowns + l);
      rhs(plan.links[l].sleeper_dof, column) -= 1.0;
      rhs(plan.links[l].ballast_dof, column) += 1.0;
    }
  }
  void solve() override { track_.solve(); }
  double unit_response(std::size_t k, DofIndex d) const override {
    return track_.rhs()(d, static_cast<Eigen::Index>(1 + k));
  }
  double patch_response(std::size_t k, const model::RailPatch& patch) const override {
    return patch_sum(patch, [&](DofIndex d) { return unit_response(k, d); });
  }
  void superpose(const std::vector<double>& /*force*/) override {}
  bool advance(const std::vector<double>& force) override {
    return track_.advance(run_.plan().unknowns > 0 ? force.data() : nullptr);
  }
  void close_window() override {}
  DofRange live() const override { return {0, track_.size()}; }
  void summarize(WindowSummary& /*summary*/) const override {}

 private:
  DynamicRun& run_;
  TrackStepper& track_;
};

/// out[r] += c0 v0[r] + c1 v1[r] + c2 v2[r] + c3 v3[r] (in that order) for r < rows: a wheel's
/// four unit responses at one node, in one loop the compiler vectorizes.
DATI_CPU_CLONES void add_four_columns(std::size_t rows, double c0, double c1, double c2, double c3,
                                      const double* __restrict v0, const double* __restrict v1,
                                      const double* __restrict v2, const double* __restrict v3,
                                      double* __restrict out) {
  for (std::size_t r = 0; r < rows; ++r) out[r] += c0 * v0[r] + c1 * v1[r] + c2 * v2[r] + c3 * v3[r];
}

/// The windowed step: the free column on W; the state outside W is exactly zero.
class WindowedTrackSolve final : public TrackSolve {
 public:
  WindowedTrackSolve(DynamicRun& run, UnitResponseCache* responses, EnvelopeTracker& envelopes,
                     WindowSummary& summary, DofIndex reach)
      : run_(run),
        track_(run.track_stepper()),
        responses_(responses),
        envelopes_(envelopes),
        summary_(summary),
        loads_(run.plan().wheel_unknowns),
        active_(track_.size(), track_.bandwidth(), reach, run.plan().config.solver.window_tolerance),
        live_{0, track_.size()},
        rhs_live_{0, track_.size()},
        window_{0, track_.size()} {}

  void begin() override {
    active_.scan(track_.displacement(), track_.velocity(), track_.acceleration(), 0, track_.size());
  }
  void open_window() override;
  void add_unknown_wheel(std::size_t j, std::int64_t step) override;
  void add_link_loads() override {}  // cached: UnitResponseCache::link
  void solve() override {
    if (window_.size() > 0) track_.solve_window(window_.first, window_.end);
  }
  double unit_response(std::size_t k, DofIndex d) const override {
    const std::size_t wheels = run_.plan().wheel_unknowns;
    if (k < wheels) return loads_[k].response(d);
    return responses_->link(k - wheels).at(d, 0);
  }
  double patch_response(std::size_t k, const model::RailPatch& patch) const override {
    const std::size_t wheels = run_.plan().wheel_unknowns;
    if (k < wheels) {
      // A patch outside every window of the load observes exactly 0 (each term adds +-0).
      const WheelLoad& load = loads_[k];
      if (patch.terms == 0 || patch.dofs[static_cast<std::size_t>(patch.terms - 1)] < load.span_first ||
          patch.dofs[0] >= load.span_end)
        return 0.0;
      return patch_sum(patch, [&](DofIndex d) { return load.response(d); });
    }
    const UnitResponseCache::Window w = responses_->link(k - wheels);
    return patch_sum(patch, [&](DofIndex d) { return w.at(d, 0); });
  }
  void superpose(const std::vector<double>& force) override;
  bool advance(const std::vector<double>& /*force*/) override {
    // The state and solution are zero outside W: the pass over W +- bandwidth updates W and builds
    // the next right-hand side, which reaches bandwidth beyond W.
    const DofIndex bandwidth = track_.bandwidth();
    rhs_live_ = {std::max<DofIndex>(0, window_.first - bandwidth),
                 std::min(track_.size(), window_.end + bandwidth)};
    return track_.advance_range(nullptr, rhs_live_.first, rhs_live_.end);
  }
  void close_window() override {
    live_ = window_;
    active_.scan(track_.displacement(), track_.velocity(), track_.acceleration(), window_.first, window_.end);
  }
  DofRange live() const override { return live_; }
  void summarize(WindowSummary& summary) const override {
    if (window_steps_ > 0) summary.mean_dofs = window_dofs_sum_ / static_cast<double>(window_steps_);
  }

 private:
  /// Adds f G to the solution's rows in W for a cached response window.
  void add_response(double* column, const UnitResponseCache::Window& w, const std::array<double, 4>& c,
                    double f) const;

  DynamicRun& run_;
  TrackStepper& track_;
  UnitResponseCache* responses_;
  EnvelopeTracker& envelopes_;
  WindowSummary& summary_;
  std::vector<WheelLoad> loads_;
  ActiveWindow active_;
  DofRange live_;      ///< the DOFs whose state may be non-zero (the last W)
  DofRange rhs_live_;  ///< the right-hand side is zero outside
  DofRange window_;    ///< this step's W
  double window_dofs_sum_ = 0.0;
  std::int64_t window_steps_ = 0;
};

void WindowedTrackSolve::open_window() {
  // W from the active rows of the last state and this step's loads; what lies outside W is
  // dropped (it is below tolerance): state and right-hand side rows set to zero.
  const WheelState& wheels = run_.wheels();
  for (std::size_t j = 0; j < wheels.patches.size(); ++j) {
    for (int k = 0; k < wheels.patches[j].terms; ++k)
      active_.include(wheels.patches[j].dofs[static_cast<std::size_t>(k)]);
    for (int k = 0; k < wheels.kinks[j].nodes; ++k)
      active_.include(wheels.kinks[j].dofs[static_cast<std::size_t>(k)]);
  }
  window_ = active_.window();
  const auto u = track_.displacement(), v = track_.velocity(), a = track_.acceleration();
  active_.drop(u, v, a, live_.first, std::min(live_.end, window_.first));
  active_.drop(u, v, a, std::max(live_.first, window_.end), live_.end);
  track_.clear_rows(rhs_live_.first, std::min(rhs_live_.end, window_.first));
  track_.clear_rows(std::max(rhs_live_.first, window_.end), rhs_live_.end);
  envelopes_.fold_zero(live_.first, std::min(live_.end, window_.first));
  envelopes_.fold_zero(std::max(live_.first, window_.end), live_.end);
  window_dofs_sum_ += static_cast<double>(window_.size());
  ++window_steps_;
  summary_.largest_dofs = std::max<std::int64_t>(summary_.largest_dofs, window_.size());
  summary_.largest_dropped = active_.largest_dropped();
}

void WindowedTrackSolve::add_unknown_wheel(std::size_t j, std::int64_t step) {
  // Its load column as a combination of cached unit responses (patch: e_w, e_theta; kink: the mass
  // and damping columns), with their windows.
  const WheelState& wheels = run_.wheels();
  const model::RailPatch& p = wheels.patches[j];
  const RailKink& kink = wheels.kinks[j];
  const KinkLoad kink_load = run_.kink_load();
  WheelLoad& load = loads_[j];
  load.nodes = 0;
  for (int k = 0; k < p.terms; ++k) {
    const std::int64_t node = p.first_element + k / 2;
    load.at(node)[static_cast<std::size_t>(k % 2)] += p.weights[static_cast<std::size_t>(k)];
  }
  for (std::size_t k = 0; k < static_cast<std::size_t>(kink.nodes); ++k) {
    std::array<double, 4>& c = load.at(kink.node[k]);
    c[2] += kink_load.mass * kink.shape[k];
    c[3] += kink_load.damping * kink.shape[k] - kink_load.speed * kink.slope[k];
  }
  for (int k = 0; k < load.nodes; ++k)
    load.window[static_cast<std::size_t>(k)] = responses_->node(load.node[static_cast<std::size_t>(k)], step);
  load.set_span();
}

void WindowedTrackSolve::add_response(double* column, const UnitResponseCache::Window& w,
                                      const std::array<double, 4>& c, double f) const {
  const double c0 = f * c[0], c1 = f * c[1], c2 = f * c[2], c3 = f * c[3];
  const DofIndex begin = std::max<DofIndex>(0, window_.first - w.first),
                 stop = std::min(w.size, window_.end - w.first);
  if (stop > begin) {
    add_four_columns(static_cast<std::size_t>(stop - begin), c0, c1, c2, c3, w.column(0) + begin,
                     w.column(1) + begin, w.column(2) + begin, w.column(3) + begin, column + w.first + begin);
  }
}

void WindowedTrackSolve::superpose(const std::vector<double>& force) {
  // u_{n+1} = u_free + sum_k f_k G_k over the responses' windows.
  double* column = track_.rhs().data();  // one column
  const std::size_t wheels = run_.plan().wheel_unknowns;
  for (std::size_t k = 0; k < wheels; ++k) {
    const double f = force[k];
    if (f == 0.0) continue;
    const WheelLoad& load = loads_[k];
    for (int m = 0; m < load.nodes; ++m) {
      add_response(column, load.window[static_cast<std::size_t>(m)],
                   load.coefficient[static_cast<std::size_t>(m)], f);
    }
  }
  for (std::size_t l = 0; l < run_.plan().links.size(); ++l) {
    const double g = force[wheels + l];
    if (g == 0.0) continue;
    const UnitResponseCache::Window w = responses_->link(l);
    const DofIndex begin = std::max<DofIndex>(0, window_.first - w.first),
                   stop = std::min(w.size, window_.end - w.first);
    for (DofIndex r = begin; r < stop; ++r) column[w.first + r] += g * w.values[r];
  }
}

}  // namespace

std::unique_ptr<TrackSolve> make_track_solve(DynamicRun& run, UnitResponseCache* responses,
                                             EnvelopeTracker& envelopes, WindowSummary& summary,
                                             DofIndex reach) {
  if (!run.plan().windowed) return std::make_unique<FullTrackSolve>(run);
  return std::make_unique<WindowedTrackSolve>(run, responses, envelopes, summary, reach);
}

}  // namespace dati::solver
