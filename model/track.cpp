#include "model/track.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

#include "model/input_rules.hpp"
#include "model/rounding.hpp"

namespace dati::model {
namespace {

void require(bool ok, const char* key, double value, const char* allowed) {
  if (!ok) {
    throw InputError(key, shown_default(value), allowed);
  }
}

void require_non_negative(const char* key, double value) {
  require(value >= 0.0 && std::isfinite(value), key, value, "must be a finite value >= 0");
}

/// The DOF count must fit DofIndex (int64) with room to spare: computed in double first.
void require_countable(const Config& config) {
  const TrackCounts counts = track_counts(config);
  constexpr double kLimit = 0x1p62;  // DofIndex arithmetic (first + offsets) stays far from overflow
  if (!(counts.dofs < kLimit)) {
    throw InputError(
        "track.sleepers", std::to_string(config.track.sleepers),
        "the track would have " + shown_default(counts.dofs) + " DOFs; at most 2^62 (DofIndex is int64)");
  }
}

/// The part of a Config a Track keeps: all but the rail irregularities and the wheel defects, which
/// the track does not model (a measured profile's table can be large).
Config track_part(const Config& config) {
  Config part;
  part.analysis = config.analysis;
  part.track = config.track;
  part.rail = config.rail;
  part.pad = config.pad;
  part.sleeper = config.sleeper;
  part.ballast = config.ballast;
  part.formation = config.formation;
  part.vehicle = config.vehicle;
  part.contact = config.contact;
  part.defects = config.defects;
  part.time = config.time;
  part.solver = config.solver;
  part.output = config.output;
  return part;
}

/// Checks what the Track itself relies on (io/ validates ranges first; this is the model's guard
/// against a Config built in code). Returns its argument so that it can run before the members'
/// initialisation.
const Config& validated(const Config& config) {
  check_sleepers(config.track.sleepers);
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
  require_countable(config);
  return config;
}

}  // namespace

TrackCounts track_counts(const Config& config) {
  TrackCounts counts;
  counts.sleepers = static_cast<double>(config.track.sleepers);
  counts.sleeper_dofs =
      config.sleeper.model == SleeperModel::Beam
          ? static_cast<double>(sleeper_beam_layout(sleeper_beam_mesh(config.sleeper, config.ballast)).dofs)
          : 1.0;
  counts.support_dofs = 3.0 + counts.sleeper_dofs;
  const double elements_per_bay = static_cast<double>(config.track.elements_per_bay);
  counts.stride = counts.support_dofs + 2.0 * (elements_per_bay - 1.0);
  counts.rail_nodes = (counts.sleepers - 1.0) * elements_per_bay + 1.0;
  counts.dofs = (counts.sleepers - 1.0) * counts.stride + counts.support_dofs;
  counts.length = (counts.sleepers - 1.0) * config.track.sleeper_spacing;
  return counts;
}

RayleighCoefficients rayleigh_from_ratios(double zeta1, double f1_hz, double zeta2, double f2_hz) {
  require_non_negative("rail.damping_ratio_1", zeta1);
  require_non_negative("rail.damping_ratio_2", zeta2);
  if (zeta1 == 0.0 && zeta2 == 0.0) return {};
  require(f1_hz > 0.0 && std::isfinite(f1_hz), "rail.damping_frequency_1", f1_hz,
          "must be a finite value > 0 Hz");
  require(f2_hz > 0.0 && std::isfinite(f2_hz), "rail.damping_frequency_2", f2_hz,
          "must be a finite value > 0 Hz");
  check_rail_damping(zeta1, f1_hz, zeta2, f2_hz);
  // Paper eq. (4): (1/2) [[1/w1, w1], [1/w2, w2]] (alpha, beta) = (zeta1, zeta2).
  const double w1 = 2.0 * std::numbers::pi * f1_hz;
  const double w2 = 2.0 * std::numbers::pi * f2_hz;
  RayleighCoefficients r;
  // At the rule's bounds (zeta2 f2 = zeta1 f1, zeta1 f2 = zeta2 f1) the coefficient is 0; the
  // rounding of 2 pi f may leave it a few ulp below: no negative damping.
  r.alpha = std::max(0.0, 2.0 * w1 * w2 * (zeta1 * w2 - zeta2 * w1) / (w2 * w2 - w1 * w1));
  r.beta = std::max(0.0, 2.0 * (zeta2 * w2 - zeta1 * w1) / (w2 * w2 - w1 * w1));
  return r;
}

namespace {

/// The support element of support_element into `e` (zeroed first), the sleeper as its mass.
void fill_support_element(const PadParams& pad, double sleeper_mass, const BallastParams& ballast,
                          const FormationParams& formation, ElementMatrices& e) {
  e.stiffness.fill(0.0);
  e.damping.fill(0.0);
  e.mass.fill(0.0);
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
  e.M(sleeper_dof, sleeper_dof) = sleeper_mass;
  e.M(ballast_dof, ballast_dof) = ballast.mass;
}

}  // namespace

ElementMatrices support_element(const PadParams& pad, const SleeperParams& sleeper,
                                const BallastParams& ballast, const FormationParams& formation) {
  ElementMatrices e;
  fill_support_element(pad, sleeper.mass, ballast, formation, e);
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

namespace {

std::optional<SleeperBeamMesh> sleeper_mesh_of(const Config& config) {
  if (config.sleeper.model != SleeperModel::Beam) return std::nullopt;
  for (std::size_t index = 0; index < config.defects.size(); ++index) {
    const TrackDefectParams& d = config.defects[index];
    if (d.type == TrackDefectType::HangingSleeper) {
      const std::string section = d.name.empty() ? "defect." + std::to_string(index + 1) : d.name;
      throw InputError(section + ".type", "hanging-sleeper",
                       "not available with sleeper.model = beam (the beam's foundation is distributed; use "
                       "sleeper.model = rigid)");
    }
  }
  return sleeper_beam_mesh(config.sleeper, config.ballast);
}

DofMap dof_map_of(const Config& config, const std::optional<SleeperBeamMesh>& mesh,
                  const SleeperBeamLayout& layout) {
  if (!mesh) return DofMap(config.track.sleepers, config.track.elements_per_bay, 1);
  return DofMap(config.track.sleepers, config.track.elements_per_bay, layout.dofs,
                sleeper_dof_names(*mesh, layout));
}

bool same_matrices(const ElementMatrices& a, const ElementMatrices& b) {
  return a.kind == b.kind && a.size == b.size && a.stiffness == b.stiffness && a.damping == b.damping &&
         a.mass == b.mass;
}

bool same_modification(const SupportModification& a, const SupportModification& b) {
  return a.pad_stiffness_factor == b.pad_stiffness_factor && a.pad_damping_factor == b.pad_damping_factor &&
         a.ballast_stiffness_factor == b.ballast_stiffness_factor &&
         a.ballast_damping_factor == b.ballast_damping_factor &&
         a.formation_stiffness_factor == b.formation_stiffness_factor &&
         a.formation_damping_factor == b.formation_damping_factor && a.gap == b.gap;
}

}  // namespace

Track::Track(const Config& config)
    : config_(track_part(validated(config))),
      profile_(config),
      sleeper_mesh_(sleeper_mesh_of(config)),
      sleeper_layout_(sleeper_mesh_ ? sleeper_beam_layout(*sleeper_mesh_) : SleeperBeamLayout{}),
      dofs_(dof_map_of(config, sleeper_mesh_, sleeper_layout_)),
      spacing_(config.track.sleeper_spacing),
      rail_(model::rail_section(config.rail)),
      rayleigh_(rayleigh_from_ratios(config.rail.damping_ratio_1, config.rail.damping_frequency_1,
                                     config.rail.damping_ratio_2, config.rail.damping_frequency_2)),
      defects_(resolve_track_defects(config.defects, config.track.sleepers, config.track.sleeper_spacing,
                                     config.track.elements_per_bay, profile_.positions())) {
  shortest_element_ = longest_element_ = element_length(0);
  if (spaced()) {
    for (std::int64_t bay = 0; bay + 1 < dofs_.sleepers(); ++bay) {
      const double le = element_length(bay * dofs_.elements_per_bay());
      shortest_element_ = std::min(shortest_element_, le);
      longest_element_ = std::max(longest_element_, le);
    }
  }
  // A uniformly spaced track's rail elements are all this one (spaced: each bay's is built as the
  // stream visits it).
  const ElementMatrices rail = beam_element(rail_, element_length(0), rayleigh_.alpha, rayleigh_.beta);
  rail_prototype_ = add_prototype(rail);
  if (sleeper_mesh_) {
    for (int e = 0; e < sleeper_mesh_->elements(); ++e) {
      const auto node = static_cast<std::size_t>(e);
      sleeper_element_dofs_.push_back({sleeper_layout_.deflection[node], sleeper_layout_.rotation[node],
                                       sleeper_layout_.deflection[node + 1],
                                       sleeper_layout_.rotation[node + 1]});
    }
  }
  for (const SupportKey key : profile_.varied_keys()) {
    if (key == SupportKey::SleeperSpacing) continue;  // the positions: the rail mesh, not the supports
    if (key == SupportKey::BallastShearStiffness || key == SupportKey::BallastShearDamping) {
      varied_shear_ = true;
    } else {
      varied_ = true;
    }
  }
  check_varying_supports();
  variants_.push_back(make_variant(SupportModification{}));
  if (config.ballast.shear_stiffness > 0.0 || config.ballast.shear_damping > 0.0 || varied_shear_) {
    shear_prototype_ = add_prototype(ballast_shear_element(config.ballast));
  }
  switch (config.track.ends) {
    case TrackEnds::SemiInfinite: {
      for (const EndSide side : {EndSide::Left, EndSide::Right}) {
        const EquivalentBeam beam = end_beam(side);
        if (!(beam.foundation_modulus > 0.0)) {
          const std::int64_t i = side == EndSide::Left ? 0 : dofs_.sleepers() - 1;
          const LocalSupport end = local_support(i);
          std::ostringstream message;
          message << "track.ends = semi-infinite needs a support chain of positive stiffness at the "
                  << (side == EndSide::Left ? "first" : "last") << " sleeper (" << i
                  << "); pad.stiffness = " << end.pad.stiffness
                  << ", ballast.stiffness = " << end.ballast.stiffness
                  << ", formation.stiffness = " << end.formation.stiffness << " N/m give none";
          throw InputError("track.ends", "semi-infinite",
                           "needs a support chain of positive stiffness (pad, ballast, formation)",
                           message.str());
        }
        end_prototypes_[static_cast<std::size_t>(side)] = add_prototype(semi_infinite_end(beam, side));
      }
      break;
    }
    case TrackEnds::Clamped: {
      // Penalty springs: kClampPenaltyFactor times the rail element's largest diagonal stiffness of
      // each DOF type (12 EI / (L^3 (1+Phi)) for w, (4+Phi) EI / (L (1+Phi)) for theta); the
      // shortest element's when the spacing varies.
      const ElementMatrices stiffest =
          spaced() ? beam_element(rail_, shortest_element_, rayleigh_.alpha, rayleigh_.beta) : rail;
      const double w_penalty = kClampPenaltyFactor * std::max(stiffest.K(0, 0), stiffest.K(2, 2));
      const double theta_penalty = kClampPenaltyFactor * std::max(stiffest.K(1, 1), stiffest.K(3, 3));
      end_prototypes_[0] = end_prototypes_[1] = add_prototype(clamped_end(w_penalty, theta_penalty));
      break;
    }
    case TrackEnds::Free:
      break;
  }

  // Defects: one variant per distinct modification, one prototype per distinct element.
  for (const auto& [sleeper, modification] : defects_.supports) {
    std::int32_t id = -1;
    for (std::size_t v = 0; v < variants_.size(); ++v) {
      if (same_modification(variants_[v].modification, modification)) id = static_cast<std::int32_t>(v);
    }
    if (id < 0) {
      SupportVariant variant = make_variant(modification);
      // What the modified support must still hold (the intact one is the user's configuration): the
      // sleeper needs its pad or its ballast link, the ballast mass its link, formation or shear.
      const double link = variant.gap ? 0.0 : variant.ballast_stiffness;
      const double formation = config.formation.stiffness * modification.formation_stiffness_factor;
      if (!varied_ && (!(variant.pad_stiffness > 0.0 || link > 0.0) ||
                       !(link > 0.0 || formation > 0.0 || config.ballast.shear_stiffness > 0.0))) {
        std::ostringstream message;
        message << "track defects at sleeper " << sleeper << " leave "
                << (variant.pad_stiffness > 0.0 || link > 0.0 ? "its ballast mass" : "its sleeper")
                << " without stiffness (pad " << variant.pad_stiffness << " N/m, sleeper-ballast "
                << (variant.gap ? "link open (hanging sleeper)" : std::to_string(link) + " N/m")
                << ", formation " << formation << " N/m): the static track would be singular";
        throw InputError("", "", message.str());
      }
      variants_.push_back(std::move(variant));
      id = static_cast<std::int32_t>(variants_.size() - 1);
    }
    if (id != 0) support_variants_.emplace_back(sleeper, id);
  }
  if (varied_) {
    // Each support must still hold (as the defects' check above for a uniform track): the sleeper
    // needs its pad or its ballast link, the ballast mass its link, formation or shear.
    for (std::int64_t i = 0; i < dofs_.sleepers(); ++i) {
      const LocalSupport local = local_support(i);
      const double link = variant_of(i).gap ? 0.0 : local.ballast.stiffness;
      const bool shear = profile_.value(SupportKey::BallastShearStiffness, i) > 0.0 ||
                         (i > 0 && profile_.value(SupportKey::BallastShearStiffness, i - 1) > 0.0);
      const bool sleeper_held = local.pad.stiffness > 0.0 || link > 0.0;
      if (!sleeper_held || !(link > 0.0 || local.formation.stiffness > 0.0 || shear)) {
        std::ostringstream message;
        message << "the support at sleeper " << i << " (x = " << sleeper_x(i) << " m) leaves "
                << (sleeper_held ? "its ballast mass" : "its sleeper") << " without stiffness (pad "
                << local.pad.stiffness << " N/m, sleeper-ballast " << link << " N/m, formation "
                << local.formation.stiffness << " N/m): the static track would be singular";
        throw InputError("", "", message.str());
      }
    }
  }
  // Rail joints: the elements on both sides of each joint node.
  std::vector<std::pair<std::int64_t, double>> element_factors;
  const std::int64_t rail_elements = dofs_.rail_nodes() - 1;
  for (const auto& [node, factor] : defects_.joints) {
    for (const std::int64_t element : {node - 1, node}) {
      if (element < 0 || element >= rail_elements) continue;
      if (!element_factors.empty() && element_factors.back().first == element) {
        element_factors.back().second *= factor;
      } else {
        element_factors.emplace_back(element, factor);
      }
    }
  }
  for (const auto& [element, factor] : element_factors) {
    RailOverride override_;
    override_.element = element;
    override_.section = rail_;
    override_.section.bending_stiffness *= factor;  // kappa G A unchanged: g = EI / kappa G A scales too
    override_.section.shear_flexibility *= factor;
    override_.prototype = add_unique_prototype(
        beam_element(override_.section, element_length(element), rayleigh_.alpha, rayleigh_.beta));
    rail_overrides_.push_back(override_);
  }
}

std::int32_t Track::add_prototype(const ElementMatrices& e) {
  prototypes_.push_back(e);
  return static_cast<std::int32_t>(prototypes_.size() - 1);
}

std::int32_t Track::add_unique_prototype(const ElementMatrices& e) {
  for (std::size_t id = 0; id < prototypes_.size(); ++id) {
    if (same_matrices(prototypes_[id], e)) return static_cast<std::int32_t>(id);
  }
  return add_prototype(e);
}

Track::SupportVariant Track::make_variant(const SupportModification& m) {
  SupportVariant variant;
  variant.modification = m;
  PadParams pad = config_.pad;
  pad.stiffness *= m.pad_stiffness_factor;
  pad.damping *= m.pad_damping_factor;
  BallastParams ballast = config_.ballast;
  ballast.stiffness *= m.ballast_stiffness_factor;
  ballast.damping *= m.ballast_damping_factor;
  FormationParams formation = config_.formation;
  formation.stiffness *= m.formation_stiffness_factor;
  formation.damping *= m.formation_damping_factor;
  variant.pad_stiffness = pad.stiffness;
  variant.pad_damping = pad.damping;
  variant.gap = m.gap;
  // The intact support's prototype is always new (the stream's first support prototype, as before
  // defects existed); the defects' are shared with any equal one.
  const bool intact = variants_.empty();
  auto add = [&](const ElementMatrices& e) { return intact ? add_prototype(e) : add_unique_prototype(e); };

  if (!sleeper_mesh_) {
    variant.ballast_stiffness = ballast.stiffness;
    variant.ballast_damping = ballast.damping;
    if (m.gap) {  // the unilateral link is not in the elements
      ballast.stiffness = 0.0;
      ballast.damping = 0.0;
    }
    variant.support_prototype = add(support_element(pad, config_.sleeper, ballast, formation));
    return variant;
  }

  // Beam sleeper: the support element holds the pad, the ballast mass and the formation; the
  // sleeper's mass and its link to the ballast are the sleeper beam elements'.
  SleeperParams no_mass = config_.sleeper;
  no_mass.mass = 0.0;
  BallastParams no_link = ballast;
  no_link.stiffness = 0.0;
  no_link.damping = 0.0;
  variant.support_prototype = add(support_element(pad, no_mass, no_link, formation));
  const SleeperBeamMesh& mesh = *sleeper_mesh_;
  const auto dofs = static_cast<std::size_t>(sleeper_layout_.dofs);
  variant.ballast_stiffness_weights.assign(dofs, 0.0);
  variant.ballast_damping_weights.assign(dofs, 0.0);
  for (int e = 0; e < mesh.elements(); ++e) {
    const auto ue = static_cast<std::size_t>(e);
    const bool centre = e + 1 == mesh.elements();
    const ElementMatrices element = sleeper_beam_element(
        mesh.sections[ue], mesh.element_length(e), mesh.foundation_stiffness[ue] * m.ballast_stiffness_factor,
        mesh.foundation_damping[ue] * m.ballast_damping_factor, centre);
    variant.sleeper_prototypes.push_back(add(element));
    // The ballast force (compression) is minus the z_b row's coupling to the sleeper DOFs applied to
    // them, minus the z_b diagonal times z_b: sum_k W_k u_k - K_bb u_b.
    const int ballast_local = element.size - 1;
    const std::array<int, 4>& local = sleeper_element_dofs_[ue];
    for (int a = 0, slot = 0; a < 4; ++a) {
      if (local[static_cast<std::size_t>(a)] < 0) continue;
      const auto k = static_cast<std::size_t>(local[static_cast<std::size_t>(a)]);
      variant.ballast_stiffness_weights[k] -= element.K(ballast_local, slot);
      variant.ballast_damping_weights[k] -= element.C(ballast_local, slot);
      ++slot;
    }
    variant.ballast_stiffness += element.K(ballast_local, ballast_local);
    variant.ballast_damping += element.C(ballast_local, ballast_local);
  }
  return variant;
}

const Track::SupportVariant& Track::variant_of(std::int64_t i) const {
  if (support_variants_.empty()) return variants_[0];
  const auto it = std::lower_bound(support_variants_.begin(), support_variants_.end(), i,
                                   [](const std::pair<std::int64_t, std::int32_t>& entry,
                                      std::int64_t sleeper) { return entry.first < sleeper; });
  if (it == support_variants_.end() || it->first != i) return variants_[0];
  return variants_[static_cast<std::size_t>(it->second)];
}

double Track::support_series_stiffness(std::int64_t i) const {
  // The profile's values (the track defects' factors are local and left out).
  const double pad = profile_.value(SupportKey::PadStiffness, i);
  // The sleeper -> ballast stiffness: the rigid sleeper's ballast spring, or the beam's whole
  // foundation (its own flexibility neglected).
  const double ballast = sleeper_mesh_ ? variants_[0].ballast_stiffness * foundation_factor(i, false)
                                       : profile_.value(SupportKey::BallastStiffness, i);
  const double formation = profile_.value(SupportKey::FormationStiffness, i);
  if (!(pad > 0.0) || !(ballast > 0.0) || !(formation > 0.0)) return 0.0;
  return 1.0 / (1.0 / pad + 1.0 / ballast + 1.0 / formation);
}

EquivalentBeam Track::end_beam(EndSide side) const {
  const std::int64_t i = side == EndSide::Left ? 0 : dofs_.sleepers() - 1;
  // The mass per length that moves with the rail in the waves the end must absorb: the rail and the
  // sleepers, which ride on the ballast spring (docs/model.md, "Semi-infinite ends").
  const double sleeper_mass =
      sleeper_mesh_ ? sleeper_mesh_->mass() : profile_.value(SupportKey::SleeperMass, i);
  return {rail_.bending_stiffness, foundation_modulus(i),
          rail_.mass_per_length + sleeper_mass / tributary_length(i)};
}

Track::LocalSupport Track::local_support(std::int64_t i) const {
  const SupportModification& m = variant_of(i).modification;
  LocalSupport s;
  s.pad.stiffness = profile_.value(SupportKey::PadStiffness, i) * m.pad_stiffness_factor;
  s.pad.damping = profile_.value(SupportKey::PadDamping, i) * m.pad_damping_factor;
  s.sleeper_mass = profile_.value(SupportKey::SleeperMass, i);
  s.ballast.mass = profile_.value(SupportKey::BallastMass, i);
  s.ballast.stiffness = profile_.value(SupportKey::BallastStiffness, i) * m.ballast_stiffness_factor;
  s.ballast.damping = profile_.value(SupportKey::BallastDamping, i) * m.ballast_damping_factor;
  s.ballast.shear_stiffness = profile_.value(SupportKey::BallastShearStiffness, i);
  s.ballast.shear_damping = profile_.value(SupportKey::BallastShearDamping, i);
  s.formation.stiffness = profile_.value(SupportKey::FormationStiffness, i) * m.formation_stiffness_factor;
  s.formation.damping = profile_.value(SupportKey::FormationDamping, i) * m.formation_damping_factor;
  return s;
}

double Track::foundation_factor(std::int64_t i, bool damping) const {
  const SupportKey key = damping ? SupportKey::BallastDamping : SupportKey::BallastStiffness;
  if (!profile_.varies(key)) return 1.0;
  return profile_.value(key, i) / profile_.uniform_value(key);
}

void Track::local_support_element(std::int64_t i, const LocalSupport& s, ElementMatrices& out) const {
  BallastParams ballast = s.ballast;
  if (sleeper_mesh_ || variant_of(i).gap) {
    // Beam sleeper: the link is the sleeper beam elements'; hanging sleeper: the unilateral link's.
    ballast.stiffness = 0.0;
    ballast.damping = 0.0;
  }
  fill_support_element(s.pad, sleeper_mesh_ ? 0.0 : s.sleeper_mass, ballast, s.formation, out);
}

void Track::check_varying_supports() const {
  if (!sleeper_mesh_) return;
  if (profile_.varies(SupportKey::SleeperMass)) {
    throw InputError("sleeper.mass", shown_real(config_.sleeper.mass),
                     "varies along the track, but sleeper.model = beam does not read it (the beam's "
                     "mass is its density and sections)");
  }
  for (const SupportKey key : {SupportKey::BallastStiffness, SupportKey::BallastDamping}) {
    if (profile_.varies(key) && !(profile_.uniform_value(key) > 0.0)) {
      throw InputError(support_key_name(key), shown_real(profile_.uniform_value(key)),
                       "varies along the track with sleeper.model = beam, which scales the sleeper's "
                       "foundation by the ratio to this value: expected > 0");
    }
  }
}

void Track::for_each_element(const std::function<void(const ElementView&)>& visit) const {
  const std::int64_t sleepers = dofs_.sleepers();
  const int per_bay = dofs_.elements_per_bay();
  const int sleeper_elements = this->sleeper_elements();
  ElementView view;
  auto end_element = [&](int side, std::int64_t node) {
    if (end_prototypes_[static_cast<std::size_t>(side)] < 0) return;
    view.kind = ElementKind::SemiInfiniteEnd;
    view.index = side;
    view.size = 2;
    view.prototype = end_prototypes_[static_cast<std::size_t>(side)];
    view.matrices = &prototypes_[static_cast<std::size_t>(view.prototype)];
    view.dofs[0] = dofs_.rail_deflection(node);
    view.dofs[1] = dofs_.rail_rotation(node);
    visit(view);
  };

  auto next_variant = support_variants_.begin();
  auto next_rail = rail_overrides_.begin();
  ElementMatrices own;  // a varying support's own element, rebuilt for each visit
  // Spaced track: the rail element of the bay being visited, rebuilt when its length or section
  // changes.
  ElementMatrices rail_own;
  double rail_own_length = -1.0;
  const BeamSection* rail_own_section = nullptr;
  end_element(0, 0);
  for (std::int64_t i = 0; i < sleepers; ++i) {
    const SupportVariant* variant = &variants_[0];
    if (next_variant != support_variants_.end() && next_variant->first == i) {
      variant = &variants_[static_cast<std::size_t>(next_variant->second)];
      ++next_variant;
    }
    view.kind = ElementKind::Support;
    view.index = i;
    view.size = 3;
    view.prototype = variant->support_prototype;
    view.matrices = &prototypes_[static_cast<std::size_t>(view.prototype)];
    if (varied_) {
      local_support_element(i, local_support(i), own);
      view.prototype = -1;
      view.matrices = &own;
    }
    view.dofs[0] = dofs_.rail_deflection(dofs_.rail_node_of_sleeper(i));
    view.dofs[1] = dofs_.sleeper(i);
    view.dofs[2] = dofs_.ballast(i);
    visit(view);
    for (int e = 0; e < sleeper_elements; ++e) {
      const ElementMatrices& element =
          prototypes_[static_cast<std::size_t>(variant->sleeper_prototypes[static_cast<std::size_t>(e)])];
      const std::array<int, 4>& local = sleeper_element_dofs_[static_cast<std::size_t>(e)];
      view.kind = ElementKind::SleeperBeam;
      view.index = i;
      view.size = element.size;
      view.prototype = variant->sleeper_prototypes[static_cast<std::size_t>(e)];
      view.matrices = &element;
      if (varied_) {
        const SleeperBeamMesh& mesh = *sleeper_mesh_;
        const auto ue = static_cast<std::size_t>(e);
        const SupportModification& m = variant->modification;
        own = sleeper_beam_element(
            mesh.sections[ue], mesh.element_length(e),
            mesh.foundation_stiffness[ue] * (foundation_factor(i, false) * m.ballast_stiffness_factor),
            mesh.foundation_damping[ue] * (foundation_factor(i, true) * m.ballast_damping_factor),
            e + 1 == mesh.elements());
        view.prototype = -1;
        view.matrices = &own;
      }
      int slot = 0;
      for (const int k : local) {
        if (k >= 0) view.dofs[static_cast<std::size_t>(slot++)] = dofs_.sleeper_dof(i, k);
      }
      view.dofs[static_cast<std::size_t>(slot)] = dofs_.ballast(i);
      visit(view);
    }
    if (shear_prototype_ >= 0 && i > 0) {
      view.kind = ElementKind::BallastShear;
      view.index = i - 1;
      view.size = 2;
      view.prototype = shear_prototype_;
      view.matrices = &prototypes_[static_cast<std::size_t>(shear_prototype_)];
      if (varied_shear_) {
        // The link between two ballast masses takes the mean of their values.
        BallastParams link;
        link.shear_stiffness = 0.5 * (profile_.value(SupportKey::BallastShearStiffness, i - 1) +
                                      profile_.value(SupportKey::BallastShearStiffness, i));
        link.shear_damping = 0.5 * (profile_.value(SupportKey::BallastShearDamping, i - 1) +
                                    profile_.value(SupportKey::BallastShearDamping, i));
        own = ballast_shear_element(link);
        view.prototype = -1;
        view.matrices = &own;
      }
      view.dofs[0] = dofs_.ballast(i - 1);
      view.dofs[1] = dofs_.ballast(i);
      visit(view);
    }
    if (i + 1 < sleepers) {
      view.kind = ElementKind::RailBeam;
      view.size = 4;
      for (int k = 0; k < per_bay; ++k) {
        const std::int64_t node = dofs_.rail_node_of_sleeper(i) + k;
        view.prototype = rail_prototype_;
        if (next_rail != rail_overrides_.end() && next_rail->element == node) {
          view.prototype = next_rail->prototype;
          ++next_rail;
        }
        view.matrices = &prototypes_[static_cast<std::size_t>(view.prototype)];
        if (spaced()) {
          const double le = bay_length(i) / per_bay;
          const BeamSection& section = rail_element_section(node);
          if (le != rail_own_length || &section != rail_own_section) {
            rail_own = beam_element(section, le, rayleigh_.alpha, rayleigh_.beta);
            rail_own_length = le;
            rail_own_section = &section;
          }
          view.prototype = -1;
          view.matrices = &rail_own;
        }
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

void Track::for_each_base_element(const std::function<void(const ElementView&)>& visit) const {
  if (!varied_ && !varied_shear_) {
    for_each_element(visit);
    return;
  }
  auto next_variant = support_variants_.begin();
  const SupportVariant* variant = &variants_[0];
  std::int64_t sleeper = -1;  // the support `variant` and `element` are of
  int element = 0;            // the next sleeper beam element of that support
  for_each_element([&](const ElementView& view) {
    const bool support = view.kind == ElementKind::Support || view.kind == ElementKind::SleeperBeam ||
                         view.kind == ElementKind::BallastShear;
    if (view.prototype >= 0 || !support) {  // any other element of its own passes as it is
      visit(view);
      return;
    }
    ElementView base = view;
    if (view.kind == ElementKind::BallastShear) {
      base.prototype = shear_prototype_;
    } else {
      if (view.index != sleeper) {
        sleeper = view.index;
        element = 0;
        variant = &variants_[0];
        while (next_variant != support_variants_.end() && next_variant->first < sleeper) ++next_variant;
        if (next_variant != support_variants_.end() && next_variant->first == sleeper)
          variant = &variants_[static_cast<std::size_t>(next_variant->second)];
      }
      base.prototype = view.kind == ElementKind::Support
                           ? variant->support_prototype
                           : variant->sleeper_prototypes[static_cast<std::size_t>(element++)];
    }
    base.matrices = &prototypes_[static_cast<std::size_t>(base.prototype)];
    visit(base);
  });
}

std::int64_t Track::element_count() const {
  const std::int64_t sleepers = dofs_.sleepers();
  std::int64_t count = sleepers * (1 + sleeper_elements()) + (sleepers - 1) * dofs_.elements_per_bay();
  if (shear_prototype_ >= 0) count += sleepers - 1;
  for (const std::int32_t end : end_prototypes_) count += end >= 0 ? 1 : 0;
  return count;
}

const BeamSection& Track::rail_element_section(std::int64_t element) const {
  if (rail_overrides_.empty()) return rail_;
  const auto it = std::lower_bound(rail_overrides_.begin(), rail_overrides_.end(), element,
                                   [](const RailOverride& o, std::int64_t e) { return o.element < e; });
  if (it == rail_overrides_.end() || it->element != element) return rail_;
  return it->section;
}

void Track::check_on_rail(double x) const {
  if (!(x >= 0.0 && x <= length())) {
    std::ostringstream message;
    message << "rail point x = " << x << " m is outside the track [0, " << length() << "] m";
    throw std::out_of_range(message.str());
  }
}

RailPoint Track::rail_point(double x) const {
  check_on_rail(x);
  const std::int64_t element = rail_element_at(x);
  const double le = element_length(element);
  const double xi = local_coordinate(x, element);
  RailPoint point;
  point.element = element;
  point.xi = xi;
  point.dofs[0] = dofs_.rail_deflection(element);
  point.dofs[1] = point.dofs[0] + 1;
  point.dofs[2] = dofs_.rail_deflection(element + 1);
  point.dofs[3] = point.dofs[2] + 1;
  const BeamSection& section = rail_element_section(element);
  point.weights = beam_deflection_shape(section, le, xi);
  point.interior_compliance = beam_interior_compliance(section, le, xi);
  return point;
}

RailPatch Track::rail_patch(double x, double half) const {
  const double le = shortest_element_;
  if (!(half >= 0.0) || !(2.0 * half <= le)) {
    std::ostringstream message;
    message << "contact patch of length " << 2.0 * half
            << " m: must be >= 0 and no longer than a rail element (" << le
            << " m); use a shorter patch or fewer elements per bay";
    throw InputError("contact.patch_length", shown_default(2.0 * half),
                     "must be >= 0 and no longer than a rail element (" + shown_default(le) + " m)",
                     message.str());
  }
  check_on_rail(x);
  RailPatch patch;
  if (half == 0.0) {
    const RailPoint centre = rail_point(x);
    patch.first_element = centre.element;
    for (std::size_t k = 0; k < 4; ++k) {
      patch.dofs[k] = centre.dofs[k];
      patch.weights[k] = centre.weights[k];
    }
    patch.interior_compliance = centre.interior_compliance;
    return patch;
  }
  const double lo = std::max(0.0, x - half), hi = std::min(length(), x + half);
  const double span = hi - lo;
  const std::int64_t elements = dofs_.rail_nodes() - 1;
  const std::int64_t first = rail_element_at(lo);
  // The element holding the end: the one before a node the patch ends on.
  std::int64_t last = 0;
  if (!spaced()) {
    last = std::min(ceil_index(hi / le) - 1, elements - 1);
  } else {
    last = rail_element_at(hi);
    if (last > first && hi <= rail_node_x(last)) --last;
  }
  last = std::max(last, first);
  patch.first_element = first;
  patch.elements = static_cast<int>(last - first + 1);
  patch.terms = 2 * (patch.elements + 1);
  for (int node = 0; node <= patch.elements; ++node) {
    const DofIndex w = dofs_.rail_deflection(first + node);
    patch.dofs[static_cast<std::size_t>(2 * node)] = w;
    patch.dofs[static_cast<std::size_t>(2 * node + 1)] = w + 1;
  }
  // Each piece [a, b] (local x in element e): mean of the shape functions by 2-point Gauss (exact for
  // the cubic shapes), weighted by the piece's share of the patch; its interior compliance.
  const double gauss = 1.0 / std::sqrt(3.0);
  double interior = 0.0;
  for (int piece = 0; piece < patch.elements; ++piece) {
    const std::int64_t e = first + piece;
    const double start = rail_node_x(e), element_end = rail_node_x(e + 1);
    const double a = std::max(lo, start) - start;
    const double b = std::min(hi, element_end) - start;
    const double share = (b - a) / span;
    const double mid = 0.5 * (a + b), piece_half = 0.5 * (b - a);
    const BeamSection& section = rail_element_section(e);
    const double length_e = element_length(e);
    for (const double sign : {-1.0, 1.0}) {
      const double xi = std::clamp((mid + sign * gauss * piece_half) / length_e, 0.0, 1.0);
      const std::array<double, 4> n = beam_deflection_shape(section, length_e, xi);
      for (std::size_t k = 0; k < 4; ++k)
        patch.weights[static_cast<std::size_t>(2 * piece) + k] += 0.5 * share * n[k];
    }
    interior += share * share * beam_patch_compliance(section, length_e, mid, piece_half);
  }
  patch.interior_compliance = interior;
  return patch;
}

double Track::spaced_node_x(std::int64_t node) const {
  const int per_bay = dofs_.elements_per_bay();
  const std::int64_t bay = node / per_bay;
  const std::int64_t inside = node % per_bay;
  const double x = sleeper_x(bay);
  if (inside == 0) return x;  // the node over the sleeper: exactly its x
  return x + static_cast<double>(inside) * (bay_length(bay) / per_bay);
}

std::int64_t Track::rail_element_at(double x) const {
  const std::int64_t elements = dofs_.rail_nodes() - 1;
  if (!spaced()) {
    return std::min(floor_index(x / (spacing_ / dofs_.elements_per_bay())), elements - 1);
  }
  const std::int64_t bay = profile_.bay_holding(x);
  const int per_bay = dofs_.elements_per_bay();
  const double local = (x - sleeper_x(bay)) / (bay_length(bay) / per_bay);
  const auto inside = std::clamp<std::int64_t>(floor_index(local), 0, per_bay - 1);
  return bay * per_bay + inside;
}

double Track::local_coordinate(double x, std::int64_t element) const {
  if (!spaced()) {
    return std::clamp(x / (spacing_ / dofs_.elements_per_bay()) - static_cast<double>(element), 0.0, 1.0);
  }
  return std::clamp((x - rail_node_x(element)) / element_length(element), 0.0, 1.0);
}

double Track::tributary_length(std::int64_t i) const {
  if (!spaced()) return spacing_;
  const std::int64_t last = dofs_.sleepers() - 1;
  if (i == 0) return bay_length(0);
  if (i == last) return bay_length(last - 1);
  return 0.5 * (bay_length(i - 1) + bay_length(i));
}

std::string Track::describe(DofIndex dof) const {
  return dofs_.describe(dof, [this](std::int64_t node) { return rail_node_x(node); });
}

double Track::pad_stiffness(std::int64_t i) const {
  return varied_ ? local_support(i).pad.stiffness : variant_of(i).pad_stiffness;
}
double Track::pad_damping(std::int64_t i) const {
  return varied_ ? local_support(i).pad.damping : variant_of(i).pad_damping;
}

double Track::pad_force(std::int64_t i, const double* u, const double* v) const {
  const DofIndex rail = dofs_.rail_deflection(dofs_.rail_node_of_sleeper(i));
  const DofIndex sleeper = dofs_.sleeper(i);
  double force = pad_stiffness(i) * (u[rail] - u[sleeper]);
  if (v != nullptr) force += pad_damping(i) * (v[rail] - v[sleeper]);
  return force;
}

double Track::ballast_force(std::int64_t i, const double* u, const double* v) const {
  const SupportVariant& support = variant_of(i);
  const DofIndex ballast = dofs_.ballast(i);
  if (sleeper_mesh_) {
    // The foundation's coupling is linear in its modulus: a varying support scales the variant's
    // (kept apart; a uniform track sums in one sequence, as it always has).
    const double stiffness_factor = varied_ ? foundation_factor(i, false) : 1.0;
    const double damping_factor = varied_ ? foundation_factor(i, true) : 1.0;
    double stiffness = -support.ballast_stiffness * u[ballast];
    for (std::size_t k = 0; k < support.ballast_stiffness_weights.size(); ++k) {
      stiffness += support.ballast_stiffness_weights[k] * u[dofs_.sleeper_dof(i, static_cast<int>(k))];
    }
    if (v == nullptr) return stiffness_factor * stiffness;
    if (!varied_) {
      double force = stiffness - support.ballast_damping * v[ballast];
      for (std::size_t k = 0; k < support.ballast_damping_weights.size(); ++k) {
        force += support.ballast_damping_weights[k] * v[dofs_.sleeper_dof(i, static_cast<int>(k))];
      }
      return force;
    }
    double damping = -support.ballast_damping * v[ballast];
    for (std::size_t k = 0; k < support.ballast_damping_weights.size(); ++k) {
      damping += support.ballast_damping_weights[k] * v[dofs_.sleeper_dof(i, static_cast<int>(k))];
    }
    return stiffness_factor * stiffness + damping_factor * damping;
  }
  const DofIndex sleeper = dofs_.sleeper(i);
  double stiffness = support.ballast_stiffness, damping = support.ballast_damping;
  if (varied_) {
    const LocalSupport local = local_support(i);
    stiffness = local.ballast.stiffness;
    damping = local.ballast.damping;
  }
  if (support.gap) {
    const UnilateralSupport link{i, sleeper, ballast, *support.gap, stiffness, damping};
    return link.force(u, v);
  }
  double force = stiffness * (u[sleeper] - u[ballast]);
  if (v != nullptr) force += damping * (v[sleeper] - v[ballast]);
  return force;
}

double Track::formation_force(std::int64_t i, const double* u, const double* v) const {
  const LocalSupport local = local_support(i);
  const auto ballast = static_cast<std::size_t>(dofs_.ballast(i));
  double force = local.formation.stiffness * u[ballast];
  if (v != nullptr) force += local.formation.damping * v[ballast];
  return force;
}

double Track::ballast_stiffness(std::int64_t i) const {
  return varied_ ? local_support(i).ballast.stiffness : variant_of(i).ballast_stiffness;
}

double Track::ballast_damping(std::int64_t i) const {
  return varied_ ? local_support(i).ballast.damping : variant_of(i).ballast_damping;
}

double Track::sleeper_mass(std::int64_t i) const {
  return profile_.value(SupportKey::SleeperMass, i);
}

std::vector<UnilateralSupport> Track::unilateral_supports() const {
  std::vector<UnilateralSupport> links;
  for (const auto& [sleeper, id] : support_variants_) {
    const SupportVariant& support = variants_[static_cast<std::size_t>(id)];
    if (!support.gap) continue;
    double stiffness = support.ballast_stiffness, damping = support.ballast_damping;
    if (varied_) {
      const LocalSupport local = local_support(sleeper);
      stiffness = local.ballast.stiffness;
      damping = local.ballast.damping;
    }
    links.push_back(
        {sleeper, dofs_.sleeper(sleeper), dofs_.ballast(sleeper), *support.gap, stiffness, damping});
  }
  return links;
}

}  // namespace dati::model
