#pragma once
// Track defects (`[defect.N]` sections, parameters.hpp TrackDefectParams): changes of
// the support at given sleepers and of the rail's bending stiffness at a node. The Track applies
// them when it builds its elements (model/track.hpp); this file turns the sections into per-support
// and per-rail-node factors, checks them, and holds the unilateral support of a hanging sleeper.
//
//   fastening       pad stiffness and damping x factors (0 and 0: a missing fastening, the pad spring
//                   and dashpot removed; the sleeper keeps its ballast).
//   ballast         the sleeper -> ballast link (rigid sleeper: K_b, C_b; beam sleeper: the whole
//                   foundation k, c) x factors.
//   formation       ballast mass -> ground K_f, C_f x factors.
//   rail-joint      the two rail elements that share the rail node nearest x (or the node over
//                   `sleeper`) get EI x bending_factor (kappa G A, mass and rotary inertia unchanged, so
//                   the shear flexibility EI / kappa G A scales too). The softened length is two
//                   elements, 2 spacing / elements_per_bay: pick elements_per_bay so that it matches the
//                   joint bars (docs/model.md, "Rail joint"). As the factor goes to 0 the soft elements
//                   carry neither moment nor shear: the rail is cut there (not a hinge).
//   hanging-sleeper a gap (m) between the sleeper and the ballast: the ballast spring and dashpot act
//                   only while z_s - z_b >= gap (unilateral). The Track's elements EXCLUDE that link
//                   (the factor is built without it); Track::unilateral_supports() names it, and the
//                   time integrator (or solve_unilateral_statics below) adds its force.
// Several defects on one support multiply their factors; a rail node under two joints multiplies
// their bending factors, and an element between two joint nodes takes the product of both.

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "model/conventions.hpp"
#include "model/parameters.hpp"

namespace dati::model {

/// The INI word of a defect type ("hanging-sleeper", "fastening", "ballast", "formation",
/// "rail-joint").
const char* track_defect_type_name(TrackDefectType type);

/// What the defects do to one support; neutral values change nothing.
struct SupportModification {
  double pad_stiffness_factor = 1.0;
  double pad_damping_factor = 1.0;
  double ballast_stiffness_factor = 1.0;
  double ballast_damping_factor = 1.0;
  double formation_stiffness_factor = 1.0;
  double formation_damping_factor = 1.0;
  std::optional<double> gap;  ///< m; set = hanging sleeper (unilateral ballast link)
};

/// The defects resolved onto the track: sorted by sleeper (rail node), one entry per modified
/// support (node).
struct ResolvedTrackDefects {
  std::vector<std::pair<std::int64_t, SupportModification>> supports;  ///< (sleeper, modification)
  std::vector<std::pair<std::int64_t, double>> joints;                 ///< (rail node, bending factor)
  bool empty() const { return supports.empty() && joints.empty(); }
};

/// Checks every section and resolves it onto the track of `sleepers` supports at `spacing` (m) with
/// `elements_per_bay` rail elements per bay. Throws std::invalid_argument naming the section and key
/// and the offending value ("defect.2.stiffness_factor = -1: must be a finite value >= 0"), for: a
/// factor out of range, a negative gap, a sleeper index outside [0, sleepers), a location given
/// twice or not at all (sleeper, or start and end, or for a rail joint x or sleeper), end < start, a
/// range that contains no sleeper, x outside the track, two hanging-sleeper sections on one sleeper.
/// positions: every sleeper's x when the spacing varies (SupportProfile::positions(); a bay's rail
/// nodes then divide it evenly); empty: sleeper i at x = i * spacing.
ResolvedTrackDefects resolve_track_defects(const std::vector<TrackDefectParams>& defects,
                                           std::int64_t sleepers, double spacing, int elements_per_bay,
                                           std::span<const double> positions = {});

/// The link of a hanging sleeper, left out of the Track's elements. With the opening
/// delta = z_s - z_b - gap (m), the force it carries (N, compression positive: it pushes the sleeper
/// up, -f on z_s, and the ballast mass down, +f on z_b) is
///   f = stiffness * delta + damping * (z_s' - z_b')   while delta > 0 (in contact),   f = 0 otherwise.
/// (Whether f < 0 from the dashpot while separating is clipped is the integrator's choice; this law
/// does not clip.)
struct UnilateralSupport {
  std::int64_t sleeper = 0;
  DofIndex sleeper_dof = 0;  ///< z_s (the rigid sleeper's DOF)
  DofIndex ballast_dof = 0;  ///< z_b
  double gap = 0.0;          ///< m, >= 0
  double stiffness = 0.0;    ///< N/m, the omitted K_b (after any ballast factor)
  double damping = 0.0;      ///< N s/m, the omitted C_b

  double opening(const double* u) const { return u[sleeper_dof] - u[ballast_dof] - gap; }
  /// The force of the law above; v may be null (no dashpot force, a static state).
  double force(const double* u, const double* v) const {
    const double delta = opening(u);
    if (!(delta > 0.0)) return 0.0;
    double f = stiffness * delta;
    if (v != nullptr) f += damping * (v[sleeper_dof] - v[ballast_dof]);
    return f;
  }
};

/// Result of solve_unilateral_statics.
struct UnilateralStatics {
  Eigen::VectorXd forces;  ///< N per support, >= 0
  int iterations = 0;      ///< active-set iterations taken
};

/// The static forces of the unilateral supports (springs only): f_j = K_j max(delta_j, 0) with
/// delta = opening_free - compliance f, where opening_free (m) is each support's opening
/// z_s - z_b - gap under the load with every unilateral link open, and compliance (m/N, symmetric
/// positive definite) the change of z_s - z_b at support j per newton of link force at support l
/// (the link's pair load: -1 on z_s, +1 on z_b), i.e. d_j^T K^-1 d_l with d = e_zs - e_zb. The linear
/// solves that give them (one per support and one for the load, on the factor of the track WITHOUT
/// these links) are the caller's: nothing is refactorized. Active-set iteration (exact in finitely
/// many steps for this positive definite problem): the active set is the supports whose opening is
/// positive; solve (diag(1/K_A) + G_AA) f_A = opening_free_A; repeat until the set is stable. Then
/// u = u_free + sum_j f_j K^-1 (e_zb - e_zs). Throws std::runtime_error if the set has not settled
/// after 4 n + 20 iterations, std::invalid_argument for mismatched sizes.
UnilateralStatics solve_unilateral_statics(const std::vector<UnilateralSupport>& supports,
                                           const Eigen::MatrixXd& compliance,
                                           const Eigen::VectorXd& opening_free);

}  // namespace dati::model
