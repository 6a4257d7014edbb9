#pragma once
// The paper's track: a Rayleigh-Timoshenko rail in finite elements on discrete supports (pad,
// sleeper, ballast mass with shear interlocking, formation), with two semi-infinite boundary
// elements. Built from the parameter structs; offers the DOF map, the element prototypes and the
// element stream in track order, and the interpolation of the rail at any x.
//
// The sleeper is a rigid mass (sleeper.model = rigid, one DOF) or a half-sleeper beam on a
// visco-elastic foundation (sleeper.model = beam, model/sleeper_beam.hpp: 2n + 1 DOFs, DofMap
// sleeper(i) = the rail seat's deflection). Track defects ([defect.N], model/track_defects.hpp)
// change single supports or the rail's bending stiffness at a node; each distinct changed support
// or rail element is one more prototype (a uniform track has one support prototype), and the
// element stream keeps its order. A hanging sleeper's ballast link is not in the elements:
// unilateral_supports() names it for the integrator.

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "model/beam_element.hpp"
#include "model/dof_map.hpp"
#include "model/element.hpp"
#include "model/parameters.hpp"
#include "model/semi_infinite.hpp"
#include "model/sleeper_beam.hpp"
#include "model/support_profile.hpp"
#include "model/track_defects.hpp"

namespace dati::model {

/// Where a point x on the rail lies and how its deflection follows from the nodal DOFs:
/// w(x) = sum_k weights[k] * u[dofs[k]]. A point load P at x has consistent nodal loads
/// weights[k] * P. interior_compliance (m/N) is the extra deflection at x of the loaded element with
/// its end nodes held (exact by static condensation of the element's interior): the rail deflection
/// under a load P at x is sum_k weights[k] u[dofs[k]] + interior_compliance * P.
struct RailPoint {
  std::int64_t element = 0;  ///< rail element containing x
  double xi = 0.0;           ///< local coordinate in [0, 1]
  std::array<DofIndex, 4> dofs{};
  std::array<double, 4> weights{};
  double interior_compliance = 0.0;
};

/// A load spread uniformly over the rail from x - half to x + half (a wheel's contact patch; clipped
/// to the track): the mean rail deflection over the patch is sum_k weights[k] * u[dofs[k]] +
/// interior_compliance * P for a patch load P, and the consistent nodal loads of P are weights[k] * P
/// (the same weights, by reciprocity). The patch covers one rail element (terms = 4: w, theta of its
/// two nodes, as RailPoint) or two (terms = 6: three nodes); interior_compliance (m/N) is the mean
/// deflection over the patch of the covered elements' interiors with their end nodes held
/// (model::beam_patch_compliance; the pieces in two elements do not interact). half = 0 gives the
/// RailPoint at x. Additive to RailPoint (solver: the wheel-rail contact, docs/dynamics.md section 5).
struct RailPatch {
  static constexpr int kMaxTerms = 6;
  std::int64_t first_element = 0;  ///< the rail element holding the patch's start
  int elements = 1;                ///< 1 or 2
  int terms = 4;                   ///< used entries of dofs and weights: 4 or 6
  std::array<DofIndex, kMaxTerms> dofs{};
  std::array<double, kMaxTerms> weights{};
  double interior_compliance = 0.0;  ///< m/N
};

/// Rayleigh coefficients C = alpha M + beta K from two modal damping ratios (paper eq. 2-4).
struct RayleighCoefficients {
  double alpha = 0.0;  ///< 1/s
  double beta = 0.0;   ///< s
};
/// Both ratios 0 gives alpha = beta = 0 whatever the frequencies. Throws InputError (naming
/// rail.damping_*) for a negative ratio, a non-positive frequency, or what model::check_rail_damping
/// refuses (f2 <= f1, ratios that would need a negative alpha or beta).
RayleighCoefficients rayleigh_from_ratios(double zeta1, double f1_hz, double zeta2, double f2_hz);

/// The support element on (w_rail over the sleeper, z_s, z_b): pad spring + dashpot rail -> sleeper,
/// sleeper mass, ballast spring + dashpot sleeper -> ballast, ballast mass, formation spring +
/// dashpot ballast -> ground. kind = Support, size = 3. Per rail seat, SI.
ElementMatrices support_element(const PadParams& pad, const SleeperParams& sleeper,
                                const BallastParams& ballast, const FormationParams& formation);
/// The ballast shear link (paper eq. 7) on (z_b,i, z_b,i+1): spring + dashpot between neighbouring
/// ballast masses. kind = BallastShear, size = 2.
ElementMatrices ballast_shear_element(const BallastParams& ballast);

/// The sizes a Config implies, computed in double (exact up to 2^53) before any DofMap or Track of
/// that size exists, so that io/ can check them against the integer types and the machine. The
/// formulas are DofMap's: per support 2 rail DOFs, the sleeper's DOFs (1 rigid, the beam layout's
/// otherwise), 1 ballast DOF; per bay 2 (elements_per_bay - 1) more.
struct TrackCounts {
  double sleepers = 0.0;
  double sleeper_dofs = 0.0;  ///< DOFs of one sleeper
  double support_dofs = 0.0;  ///< DOFs of one support (rail node over it, sleeper, ballast)
  double stride = 0.0;        ///< DOFs per support and its bay
  double rail_nodes = 0.0;
  double dofs = 0.0;
  double length = 0.0;  ///< m, (sleepers - 1) * track.sleeper_spacing (nominal: model::track_length counts
                        ///< the zones' sleeper_spacing)
};
/// Throws InputError (naming the sleeper.* key) for a beam sleeper whose mesh is invalid.
TrackCounts track_counts(const Config& config);

class Track {
 public:
  /// Throws InputError naming the key for what the track cannot be built from: fewer than
  /// model::kMinimumSleepers sleepers, a non-positive spacing, negative support values, rail damping
  /// that model::check_rail_damping refuses, a track too large to index.
  explicit Track(const Config& config);

  const DofMap& dofs() const { return dofs_; }
  /// track.sleeper_spacing, m: every bay's length unless a [zone.N] sets sleeper_spacing (spaced()).
  double sleeper_spacing() const { return spacing_; }
  /// True when the sleeper spacing varies along the track: the bays, and the rail elements in them,
  /// then have lengths of their own (each bay's elements_per_bay elements share its length).
  bool spaced() const { return profile_.spaced(); }
  double sleeper_x(std::int64_t i) const {
    return !profile_.spaced() ? static_cast<double>(i) * spacing_ : profile_.position(i);
  }
  /// Length of bay b, between sleepers b and b + 1, m: the spacing the zones give there, exactly (so
  /// that bays of one spacing have the same rail elements; x_{b+1} = x_b + bay_length(b) rounded).
  double bay_length(std::int64_t bay) const {
    return !profile_.spaced() ? spacing_ : profile_.value(SupportKey::SleeperSpacing, bay);
  }
  /// Length of rail element `element` (its bay's length / elements_per_bay), m.
  double element_length(std::int64_t element) const {
    if (!profile_.spaced()) return spacing_ / dofs_.elements_per_bay();
    return bay_length(element / dofs_.elements_per_bay()) / dofs_.elements_per_bay();
  }
  /// The shortest rail element, m (the bound of a contact patch's length).
  double shortest_element_length() const { return shortest_element_; }
  /// The longest rail element, m.
  double longest_element_length() const { return longest_element_; }
  double rail_node_x(std::int64_t node) const {
    if (!profile_.spaced()) return static_cast<double>(node) * (spacing_ / dofs_.elements_per_bay());
    return spaced_node_x(node);
  }
  /// The rail element holding x (the last one at x = length()), x within [0, length()].
  std::int64_t rail_element_at(double x) const;
  /// The length of rail the sleeper's support carries, m: the mean of its two bays (its one bay at
  /// an end); the sleeper spacing on a uniformly spaced track.
  double tributary_length(std::int64_t i) const;
  double length() const { return sleeper_x(dofs_.sleepers() - 1); }
  std::int64_t middle_sleeper() const { return (dofs_.sleepers() - 1) / 2; }
  /// DofMap::describe with this track's positions ("rail node 12 deflection (x = 1.3 m)").
  std::string describe(DofIndex dof) const;

  /// Series stiffness of support i's chain pad-ballast-formation, N/m, and the equivalent continuous
  /// foundation modulus k = K_series / tributary_length(i), N/m^2: the semi-infinite ends take those
  /// of the end sleepers (the first for the left end, the last for the right).
  double support_series_stiffness(std::int64_t i) const;
  double foundation_modulus(std::int64_t i) const {
    return support_series_stiffness(i) / tributary_length(i);
  }
  /// The rail's section (EI, shear flexibility, mass and rotary inertia per length).
  const BeamSection& rail_section() const { return rail_; }
  /// The rail's Rayleigh damping coefficients (paper eq. 2-4).
  const RayleighCoefficients& rail_damping() const { return rayleigh_; }
  /// The equivalent continuous beam of the semi-infinite end on `side`: rail EI, the end sleeper's
  /// foundation_modulus(i), and the mass per length of rail plus sleepers (m_rail + M_s / the end
  /// sleeper's tributary_length),
  /// which sets the ends' dashpot.
  EquivalentBeam end_beam(EndSide side) const;

  const std::vector<ElementMatrices>& prototypes() const { return prototypes_; }
  const ElementMatrices& prototype(std::int32_t id) const {
    return prototypes_[static_cast<std::size_t>(id)];
  }

  /// Every element once, in track order: the left end element (unless ends = free); then for each
  /// sleeper i: its support element, (beam sleeper: its sleeper beam elements, end to centre, with
  /// index = i), the ballast shear link (i-1, i) (when the ballast has shear
  /// stiffness or damping), and, for i < sleepers-1, the rail elements of bay i from left to right;
  /// last the right end element. DOFs make their first appearance in increasing DOF order; their last
  /// appearances do too, with two exceptions that the DofMap's numbering makes unavoidable: a
  /// sleeper's z_s (last seen in its support element) closes before the w, theta of the rail node
  /// above it (last seen in the bay's first rail element), and, with ballast shear, z_b closes in the
  /// link to the next ballast mass, after the bay's rail nodes (and, with free ends, the end rail
  /// nodes' rotations, which have no end element). The front (DOFs seen and not yet
  /// closed) is 4 DOFs wide, 5 with ballast shear, whatever the track length. Beam sleeper: within a
  /// support the order of first and last appearances follows the sleeper elements, not the DOF
  /// numbers (z_b appears with the first sleeper element), and the front is 7 DOFs when the rail seat
  /// is a node of the first sleeper element (the default n = 3), else 8, one more with ballast
  /// shear (docs/model.md). The view lives on the stack and is valid during the call only; nothing is
  /// allocated.
  void for_each_element(const std::function<void(const ElementView&)>& visit) const;
  std::int64_t element_count() const;
  /// The element stream of the same track with every support key at its uniform value, the track
  /// defects kept: for_each_element's order and views, each support, sleeper beam and shear element
  /// that a varying support gives an element of its own replaced by the one the track without
  /// [zone.N], [field.N] and supports_file has (its prototype); every other element as
  /// for_each_element gives it. for_each_element itself when nothing varies. solver::SymmetricSparse
  /// assembles the step's operators from it, so that their rows repeat as for a uniform track, and adds the
  /// varying support as per-sleeper corrections (every support entry is linear in the support's values).
  void for_each_base_element(const std::function<void(const ElementView&)>& visit) const;

  /// The rail at x, 0 <= x <= length(); throws std::out_of_range outside.
  RailPoint rail_point(double x) const;
  /// A load spread uniformly over [x - half, x + half] clipped to [0, length()] (RailPatch); x as
  /// rail_point. Throws InputError when 2 half (m) exceeds shortest_element_length() or is negative.
  RailPatch rail_patch(double x, double half) const;

  /// Rail-sleeper (pad) force at support i, N, positive when the pad is compressed (rail pushes down):
  /// K_p (w_rail - z_s) + C_p (w_rail' - z_s'). u, v: global displacement and velocity vectors
  /// (size dofs().size()); v may be null (no dashpot force, e.g. a static state).
  double pad_force(std::int64_t i, const double* u, const double* v) const;
  /// Sleeper-ballast force at support i, N, positive in compression: K_b (z_s - z_b) + C_b (...).
  /// Beam sleeper: the whole foundation's force, int k (w_s - z_b) dy + int c (w_s' - z_b') dy.
  /// Hanging sleeper: the unilateral link's force (UnilateralSupport::force), 0 while the gap is open.
  /// Pad and ballast values are the support's own (after its defects).
  double ballast_force(std::int64_t i, const double* u, const double* v) const;
  /// Ballast-formation force at support i, N, positive in compression: K_f z_b + C_f z_b' (the
  /// support's own values, after its defects); v may be null.
  double formation_force(std::int64_t i, const double* u, const double* v) const;
  /// The sleeper-ballast link's stiffness and damping at support i (N/m, N s/m; rigid sleepers; a
  /// hanging sleeper's omitted link), after its defects.
  double ballast_stiffness(std::int64_t i) const;
  double ballast_damping(std::int64_t i) const;
  /// The sleeper's mass at support i, kg per rail seat (rigid sleepers).
  double sleeper_mass(std::int64_t i) const;

  // --- Track defects and the flexible sleeper (additions) ---

  /// The links left out of the elements, one per hanging sleeper, in sleeper order; empty without
  /// hanging-sleeper defects. The integrator adds each link's force (UnilateralSupport::force) as a
  /// pair load: -f on sleeper_dof, +f on ballast_dof.
  std::vector<UnilateralSupport> unilateral_supports() const;
  /// The defects as resolved onto this track (sorted by sleeper / rail node).
  const ResolvedTrackDefects& defects() const { return defects_; }
  /// The section of rail element `element` (rail_section() except next to a rail joint).
  const BeamSection& rail_element_section(std::int64_t element) const;
  /// Pad stiffness and damping of support i (N/m, N s/m): its own values (SupportProfile), after its
  /// defects.
  double pad_stiffness(std::int64_t i) const;
  double pad_damping(std::int64_t i) const;

  /// The support along the line: the per-sleeper values of the keys that vary ([zone.N],
  /// [field.N], [track] supports_file), before the track defects' factors.
  const SupportProfile& supports() const { return profile_; }

  /// True for sleeper.model = beam.
  bool flexible_sleepers() const { return sleeper_mesh_.has_value(); }
  /// The half-sleeper mesh and DOF layout (sleeper.model = beam only; precondition flexible_sleepers()).
  const SleeperBeamMesh& sleeper_mesh() const { return *sleeper_mesh_; }
  const SleeperBeamLayout& sleeper_layout() const { return sleeper_layout_; }
  /// Sleeper beam elements per support (0 for a rigid sleeper).
  int sleeper_elements() const { return flexible_sleepers() ? sleeper_mesh_->elements() : 0; }

 private:
  /// Throws std::out_of_range unless 0 <= x <= length() (rail_point's message).
  void check_on_rail(double x) const;
  /// One distinct support: its prototypes and the values its forces need.
  struct SupportVariant {
    SupportModification modification;  ///< what made it (neutral for the intact support)
    std::int32_t support_prototype =
        -1;  ///< pad + (rigid: sleeper mass, ballast link) + ballast mass + formation
    std::vector<std::int32_t> sleeper_prototypes;   ///< beam sleeper: one per element, end to centre
    double pad_stiffness = 0.0, pad_damping = 0.0;  ///< N/m, N s/m
    double ballast_stiffness = 0.0,
           ballast_damping = 0.0;  ///< rigid: the sleeper -> ballast link (hanging: the omitted one)
    std::optional<double> gap;     ///< hanging sleeper, m
    /// Beam sleeper: ballast force = sum_k weight[k] u[sleeper_dof(i, k)] - total u[z_b] (+ damping).
    std::vector<double> ballast_stiffness_weights, ballast_damping_weights;
  };
  struct RailOverride {
    std::int64_t element = 0;
    std::int32_t prototype = -1;
    BeamSection section;
  };
  /// Support i's values: the profile's (uniform or varying), times its defects' factors.
  struct LocalSupport {
    PadParams pad;
    double sleeper_mass = 0.0;
    BallastParams ballast;
    FormationParams formation;
  };
  LocalSupport local_support(std::int64_t i) const;
  /// Support i's own element (varying supports): the support element into `out`.
  void local_support_element(std::int64_t i, const LocalSupport& s, ElementMatrices& out) const;
  /// Beam sleeper, varying supports: the ratio of support i's ballast stiffness (damping) to the
  /// uniform value, which scales the sleeper's foundation.
  double foundation_factor(std::int64_t i, bool damping) const;
  void check_varying_supports() const;
  std::int32_t add_prototype(const ElementMatrices& e);
  std::int32_t add_unique_prototype(const ElementMatrices& e);
  SupportVariant make_variant(const SupportModification& m);
  const SupportVariant& variant_of(std::int64_t i) const;

  Config config_;
  SupportProfile profile_;
  /// True when a key of the support element varies along the track (each support then has an
  /// element of its own, built as the stream visits it); varied_shear_ likewise for the shear links.
  bool varied_ = false;
  bool varied_shear_ = false;
  std::optional<SleeperBeamMesh> sleeper_mesh_;  ///< sleeper.model = beam only
  SleeperBeamLayout sleeper_layout_;             ///< empty for a rigid sleeper
  DofMap dofs_;
  double spacing_;
  double shortest_element_ = 0.0, longest_element_ = 0.0;
  double spaced_node_x(std::int64_t node) const;
  /// Local coordinate of x in rail element e, in [0, 1] (x / le - e on a uniformly spaced track).
  double local_coordinate(double x, std::int64_t element) const;
  BeamSection rail_;
  RayleighCoefficients rayleigh_;
  std::vector<ElementMatrices> prototypes_;
  // Prototype ids used by the stream, filled by the constructor.
  std::int32_t rail_prototype_ = -1;
  std::int32_t shear_prototype_ = -1;                   ///< -1 when the ballast has no shear coupling
  std::array<std::int32_t, 2> end_prototypes_{-1, -1};  ///< -1 for free ends
  ResolvedTrackDefects defects_;
  std::vector<SupportVariant> variants_;  ///< [0] the intact support
  /// (sleeper, index into variants_) for every support that is not variants_[0], sorted by sleeper.
  std::vector<std::pair<std::int64_t, std::int32_t>> support_variants_;
  std::vector<RailOverride> rail_overrides_;  ///< rail elements next to a joint, sorted by element
  /// Beam sleeper: per sleeper element, the local sleeper DOF k of (w1, theta1, w2, theta2); -1 = held.
  std::vector<std::array<int, 4>> sleeper_element_dofs_;
};

}  // namespace dati::model
