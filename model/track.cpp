#include "model/track.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

namespace dati::model {
namespace {

void require(bool ok, const char* key, double value, const char* allowed) {
  if (!ok) {
    std::ostringstream message;
    message << key << " = " << value << ": " << allowed;
    throw std::invalid_argument(message.str());
  }
}

void require_non_negative(const char* key, double value) {
  require(value >= 0.0 && std::isfinite(value), key, value, "must be a finite value >= 0");
}

/// Checks what the Track itself relies on (io/ validates ranges first; this is the model's guard
/// against a Config built in code). Returns its argument so that it can run before the members'
/// initialisation.
const Config& validated(const Config& config) {
  if (config.sleeper.model == SleeperModel::Beam) {
    throw std::invalid_argument("sleeper.model = beam is not implemented yet");
  }
  require(config.track.sleepers >= 2, "track.sleepers", static_cast<double>(config.track.sleepers),
          "must be at least 2");
  require(config.track.elements_per_bay >= 1, "track.elements_per_bay", config.track.elements_per_bay,
          "must be at least 1");
  require(config.track.sleeper_spacing > 0.0 && std::isfinite(config.track.sleeper_spacing),
          "track.sleeper_spacing", config.track.sleeper_spacing, "must be a finite value > 0");
  require_non_negative("pad.stiffness", config.pad.stiffness);
  require_non_negative("pad.damping", config.pad.damping);
  require_non_negative("sleeper.mass", config.sleeper.mass);
  require_non_negative("ballast.mass", config.ballast.mass);
  require_non_negative("ballast.stiffness", config.ballast.stiffness);
  require_non_negative("ballast.damping", config.ballast.damping);
  require_non_negative("ballast.shear_stiffness", config.ballast.shear_stiffness);
  require_non_negative("ballast.shear_damping", config.ballast.shear_damping);
  require_non_negative("formation.stiffness", config.formation.stiffness);
  require_non_negative("formation.damping", config.formation.damping);
  return config;
}

}  // namespace

RayleighCoefficients rayleigh_from_ratios(double zeta1, double f1_hz, double zeta2, double f2_hz) {
  require_non_negative("rail.damping_ratio_1", zeta1);
  require_non_negative("rail.damping_ratio_2", zeta2);
  if (zeta1 == 0.0 && zeta2 == 0.0) return {};
  require(f1_hz > 0.0 && std::isfinite(f1_hz), "rail.damping_frequency_1", f1_hz,
          "must be a finite value > 0 Hz");
  require(f2_hz > 0.0 && std::isfinite(f2_hz), "rail.damping_frequency_2", f2_hz,
          "must be a finite value > 0 Hz");
  require(f1_hz != f2_hz, "rail.damping_frequency_2", f2_hz,
          "must differ from rail.damping_frequency_1 (two modal ratios need two frequencies)");
  // Paper eq. (4): (1/2) [[1/w1, w1], [1/w2, w2]] (alpha, beta) = (zeta1, zeta2).
  const double w1 = 2.0 * std::numbers::pi * f1_hz;
  const double w2 = 2.0 * std::numbers::pi * f2_hz;
  RayleighCoefficients r;
  r.alpha = 2.0 * w1 * w2 * (zeta1 * w2 - zeta2 * w1) / (w2 * w2 - w1 * w1);
  r.beta = 2.0 * (zeta2 * w2 - zeta1 * w1) / (w2 * w2 - w1 * w1);
  if (r.alpha < 0.0 || r.beta < 0.0) {
    std::ostringstream message;
    message << "rail.damping_ratio_1 = " << zeta1 << " at rail.damping_frequency_1 = " << f1_hz
            << " Hz and rail.damping_ratio_2 = " << zeta2 << " at rail.damping_frequency_2 = " << f2_hz
            << " Hz give Rayleigh alpha = " << r.alpha << " 1/s, beta = " << r.beta
            << " s; a negative coefficient means negative damping of some modes (the ratio must not fall "
               "faster than 1/f nor rise faster than f between the two frequencies)";
    throw std::invalid_argument(message.str());
  }
  return r;
}

ElementMatrices support_element(const PadParams& pad, const SleeperParams& sleeper,
                                const BallastParams& ballast, const FormationParams& formation) {
  ElementMatrices e;
  e.kind = ElementKind::Support;
  e.size = 3;
  constexpr int rail = 0, sleeper_dof = 1, ballast_dof = 2;
  // Chain rail -(pad)- sleeper -(ballast)- ballast mass -(formation)- ground.
  auto chain = [&](auto&& entry, double pad_value, double ballast_value, double formation_value) {
    entry(rail, rail) = pad_value;
    entry(rail, sleeper_dof) = entry(sleeper_dof, rail) = -pad_value;
    entry(sleeper_dof, sleeper_dof) = pad_value + ballast_value;
    entry(sleeper_dof, ballast_dof) = entry(ballast_dof, sleeper_dof) = -ballast_value;
    entry(ballast_dof, ballast_dof) = ballast_value + formation_value;
  };
  chain([&](int i, int j) -> double& { return e.K(i, j); }, pad.stiffness, ballast.stiffness,
        formation.stiffness);
  chain([&](int i, int j) -> double& { return e.C(i, j); }, pad.damping, ballast.damping, formation.damping);
  e.M(sleeper_dof, sleeper_dof) = sleeper.mass;
  e.M(ballast_dof, ballast_dof) = ballast.mass;
  return e;
}

ElementMatrices ballast_shear_element(const BallastParams& ballast) {
  ElementMatrices e;
  e.kind = ElementKind::BallastShear;
  e.size = 2;
  e.K(0, 0) = e.K(1, 1) = ballast.shear_stiffness;
  e.K(0, 1) = e.K(1, 0) = -ballast.shear_stiffness;
  e.C(0, 0) = e.C(1, 1) = ballast.shear_damping;
  e.C(0, 1) = e.C(1, 0) = -ballast.shear_damping;
  return e;
}

Track::Track(const Config& config)
    : dofs_(validated(config).track.sleepers, config.track.elements_per_bay, 1),
      spacing_(config.track.sleeper_spacing),
      config_(config),
      rail_(model::rail_section(config.rail)),
      rayleigh_(rayleigh_from_ratios(config.rail.damping_ratio_1, config.rail.damping_frequency_1,
                                     config.rail.damping_ratio_2, config.rail.damping_frequency_2)) {
  auto add = [this](const ElementMatrices& e) {
    prototypes_.push_back(e);
    return static_cast<std::int32_t>(prototypes_.size() - 1);
  };
  const ElementMatrices rail = beam_element(rail_, element_length(), rayleigh_.alpha, rayleigh_.beta);
  rail_prototype_ = add(rail);
  support_prototype_ = add(support_element(config.pad, config.sleeper, config.ballast, config.formation));
  if (config.ballast.shear_stiffness > 0.0 || config.ballast.shear_damping > 0.0) {
    shear_prototype_ = add(ballast_shear_element(config.ballast));
  }
  switch (config.track.ends) {
    case TrackEnds::SemiInfinite: {
      const EquivalentBeam beam = end_beam();
      if (!(beam.foundation_modulus > 0.0)) {
        std::ostringstream message;
        message << "track.ends = semi-infinite needs a support chain of positive stiffness; pad.stiffness = "
                << config.pad.stiffness << ", ballast.stiffness = " << config.ballast.stiffness
                << ", formation.stiffness = " << config.formation.stiffness << " N/m give none";
        throw std::invalid_argument(message.str());
      }
      end_prototypes_[0] = add(semi_infinite_end(beam, EndSide::Left));
      end_prototypes_[1] = add(semi_infinite_end(beam, EndSide::Right));
      break;
    }
    case TrackEnds::Clamped: {
      // Penalty springs: kClampPenaltyFactor times the rail element's largest diagonal stiffness of
      // each DOF type (12 EI / (L^3 (1+Phi)) for w, (4+Phi) EI / (L (1+Phi)) for theta).
      const double w_penalty = kClampPenaltyFactor * std::max(rail.K(0, 0), rail.K(2, 2));
      const double theta_penalty = kClampPenaltyFactor * std::max(rail.K(1, 1), rail.K(3, 3));
      end_prototypes_[0] = end_prototypes_[1] = add(clamped_end(w_penalty, theta_penalty));
      break;
    }
    case TrackEnds::Free:
      break;
  }
}

double Track::support_series_stiffness() const {
  const double pad = config_.pad.stiffness;
  const double ballast = config_.ballast.stiffness;
  const double formation = config_.formation.stiffness;
  if (!(pad > 0.0) || !(ballast > 0.0) || !(formation > 0.0)) return 0.0;
  return 1.0 / (1.0 / pad + 1.0 / ballast + 1.0 / formation);
}

EquivalentBeam Track::end_beam() const {
  // The mass per length that moves with the rail in the waves the end must absorb: the rail and the
  // sleepers, which ride on the ballast spring (docs/model.md, "Semi-infinite ends").
  return {rail_.bending_stiffness, foundation_modulus(),
          rail_.mass_per_length + config_.sleeper.mass / spacing_};
}

void Track::for_each_element(const std::function<void(const ElementView&)>& visit) const {
  const std::int64_t sleepers = dofs_.sleepers();
  const int per_bay = dofs_.elements_per_bay();
  ElementView view;
  auto end_element = [&](int side, std::int64_t node) {
    if (end_prototypes_[static_cast<std::size_t>(side)] < 0) return;
    view.kind = ElementKind::SemiInfiniteEnd;
    view.index = side;
    view.size = 2;
    view.prototype = end_prototypes_[static_cast<std::size_t>(side)];
    view.dofs[0] = dofs_.rail_deflection(node);
    view.dofs[1] = dofs_.rail_rotation(node);
    visit(view);
  };

  end_element(0, 0);
  for (std::int64_t i = 0; i < sleepers; ++i) {
    view.kind = ElementKind::Support;
    view.index = i;
    view.size = 3;
    view.prototype = support_prototype_;
    view.dofs[0] = dofs_.rail_deflection(dofs_.rail_node_of_sleeper(i));
    view.dofs[1] = dofs_.sleeper(i);
    view.dofs[2] = dofs_.ballast(i);
    visit(view);
    if (shear_prototype_ >= 0 && i > 0) {
      view.kind = ElementKind::BallastShear;
      view.index = i - 1;
      view.size = 2;
      view.prototype = shear_prototype_;
      view.dofs[0] = dofs_.ballast(i - 1);
      view.dofs[1] = dofs_.ballast(i);
      visit(view);
    }
    if (i + 1 < sleepers) {
      view.kind = ElementKind::RailBeam;
      view.size = 4;
      view.prototype = rail_prototype_;
      for (int k = 0; k < per_bay; ++k) {
        const std::int64_t node = dofs_.rail_node_of_sleeper(i) + k;
        view.index = node;
        view.dofs[0] = dofs_.rail_deflection(node);
        view.dofs[1] = view.dofs[0] + 1;
        view.dofs[2] = dofs_.rail_deflection(node + 1);
        view.dofs[3] = view.dofs[2] + 1;
        visit(view);
      }
    }
  }
  end_element(1, dofs_.rail_nodes() - 1);
}

std::int64_t Track::element_count() const {
  const std::int64_t sleepers = dofs_.sleepers();
  std::int64_t count = sleepers + (sleepers - 1) * dofs_.elements_per_bay();
  if (shear_prototype_ >= 0) count += sleepers - 1;
  for (const std::int32_t end : end_prototypes_) count += end >= 0 ? 1 : 0;
  return count;
}

RailPoint Track::rail_point(double x) const {
  if (!(x >= 0.0 && x <= length())) {
    std::ostringstream message;
    message << "rail point x = " << x << " m is outside the track [0, " << length() << "] m";
    throw std::out_of_range(message.str());
  }
  const double le = element_length();
  const std::int64_t elements = dofs_.rail_nodes() - 1;
  const std::int64_t element = std::min(static_cast<std::int64_t>(std::floor(x / le)), elements - 1);
  const double xi = std::clamp(x / le - static_cast<double>(element), 0.0, 1.0);
  RailPoint point;
  point.element = element;
  point.xi = xi;
  point.dofs[0] = dofs_.rail_deflection(element);
  point.dofs[1] = point.dofs[0] + 1;
  point.dofs[2] = dofs_.rail_deflection(element + 1);
  point.dofs[3] = point.dofs[2] + 1;
  point.weights = beam_deflection_shape(rail_, le, xi);
  point.interior_compliance = beam_interior_compliance(rail_, le, xi);
  return point;
}

double Track::pad_force(std::int64_t i, const double* u, const double* v) const {
  const DofIndex rail = dofs_.rail_deflection(dofs_.rail_node_of_sleeper(i));
  const DofIndex sleeper = dofs_.sleeper(i);
  double force = config_.pad.stiffness * (u[rail] - u[sleeper]);
  if (v != nullptr) force += config_.pad.damping * (v[rail] - v[sleeper]);
  return force;
}

double Track::ballast_force(std::int64_t i, const double* u, const double* v) const {
  const DofIndex sleeper = dofs_.sleeper(i);
  const DofIndex ballast = dofs_.ballast(i);
  double force = config_.ballast.stiffness * (u[sleeper] - u[ballast]);
  if (v != nullptr) force += config_.ballast.damping * (v[sleeper] - v[ballast]);
  return force;
}

}  // namespace dati::model
