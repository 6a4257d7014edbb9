#pragma once
// The flexible sleeper (paper §3.3, `[sleeper] model = beam`): half of a monoblock sleeper as
// Timoshenko beam elements (non-uniform section: one section per element) on a visco-elastic
// Winkler foundation that connects the sleeper to the ballast mass below it.
//
// Geometry: y runs along the sleeper from its end (y = 0) to the track centre (y = length); the rail
// seat, where the pad connects, is at y = rail_seat. The sleeper deflection w_s(y) is positive
// DOWNWARD, theta_s its cross-section rotation, positive when w_s grows with y (the rail element's
// conventions, model/beam_element.hpp). The loading of the two rails is symmetric (the single-rail
// model), so the centre node's rotation is 0 by symmetry: it is not a DOF.
//
// Foundation: the distributed spring k (N/m^2) and dashpot c (N s/m^2) act between the sleeper and
// the ballast mass z_b of the support: energy (1/2) int k (w_s(y) - z_b)^2 dy. Per element, with the
// element's deflection shape functions N_w (Friedman & Kosmatka, model/beam_element.hpp):
//   K_FF = k int N_w^T N_w dy  on (w1, theta1, w2, theta2),
//   coupling to z_b  -k int N_w dy = -k l (1/2, l/12, 1/2, -l/12)   (independent of Phi),
//   K_bb = k l.
// For an Euler-Bernoulli element (Phi = 0) K_FF is exactly the paper's eq. (5) (Thambiratnam):
// 13kl/35, 11kl^2/210, 9kl/70, -13kl^2/420, kl^3/105, -kl^3/140; for a Timoshenko element it is the
// same integral with the element's own (Phi-dependent) shape functions, so that the foundation sees
// the deflection the element actually has. The damping is the same matrix with c for k. The
// sleeper's mass is the element's consistent mass (rho A and rho I); the foundation has no mass (the
// ballast mass is the support element's).
//
// Local DOF numbering of one sleeper, k = 0 .. dofs-1 (DofMap::sleeper_dof(i, k)): k = 0 is the
// rail seat's deflection (DofMap::sleeper(i), where the pad connects); then, node by node from the
// end to the centre, each node's w and theta, skipping the rail seat's w (already k = 0) and the
// centre node's theta. A half sleeper of n elements has 2n + 1 DOFs.

#include <array>
#include <string>
#include <vector>

#include "model/beam_element.hpp"
#include "model/element.hpp"
#include "model/parameters.hpp"

namespace dati::model {

/// The half sleeper's mesh and per-element data, SI.
struct SleeperBeamMesh {
  std::vector<double> nodes;                 ///< y of each node (m), 0 (sleeper end) .. length (centre)
  std::vector<BeamSection> sections;         ///< per element, end to centre
  std::vector<double> foundation_stiffness;  ///< per element, N/m^2
  std::vector<double> foundation_damping;    ///< per element, N s/m^2
  int rail_seat_node = 0;                    ///< the node at y = rail_seat
  int elements() const { return static_cast<int>(sections.size()); }
  double element_length(int e) const {
    return nodes[static_cast<std::size_t>(e) + 1] - nodes[static_cast<std::size_t>(e)];
  }
  /// The whole foundation, int k dy (N/m) and int c dy (N s/m).
  double total_foundation_stiffness() const;
  double total_foundation_damping() const;
  /// The sleeper's mass, int rho A dy, kg.
  double mass() const;
};

/// The mesh of [sleeper] (model = beam). The nodes include y = 0, rail_seat, length - centre_length
/// and length; the `elements` are shared among these (2 or 3) segments in proportion to their
/// lengths (each at least one), uniform inside a segment. An element lies either in the centre part
/// or outside it: its section is (centre_)height x (centre_)width unless `heights` / `widths` give
/// one per element, and its foundation is foundation_stiffness (x centre_factor in the centre part);
/// an empty foundation_stiffness (damping) is ballast.stiffness (damping) spread so that the whole
/// foundation equals it. Throws std::invalid_argument naming the sleeper.* key and its value for
/// any value out of its range (parameters.hpp) or a derived foundation without length.
SleeperBeamMesh sleeper_beam_mesh(const SleeperParams& sleeper, const BallastParams& ballast);

/// The section of a rectangle height x width of the sleeper's material: EI = E b h^3 / 12,
/// g = EI / (kappa G b h), rho A = rho b h, rho I = rho b h^3 / 12.
BeamSection sleeper_section(const SleeperParams& sleeper, double height, double width);

/// Where each node's DOFs are in the sleeper's local numbering (see the file comment).
struct SleeperBeamLayout {
  std::vector<int> deflection;  ///< local k of node j's w
  std::vector<int> rotation;    ///< local k of node j's theta; -1 for the centre node (held by symmetry)
  int dofs = 0;                 ///< 2 elements + 1
};
SleeperBeamLayout sleeper_beam_layout(const SleeperBeamMesh& mesh);

/// Names of the local DOFs for messages (DofMap::describe), e.g. "rail seat deflection (y = 0.5 m)",
/// "node 0 rotation (y = 0 m)".
std::vector<std::string> sleeper_dof_names(const SleeperBeamMesh& mesh, const SleeperBeamLayout& layout);

/// One sleeper beam element of length l (m) on the foundation k (N/m^2), c (N s/m^2): DOFs
/// (w1, theta1, w2, theta2, z_b), size 5, or, with centre_end (node 2 is the sleeper's centre, its
/// theta held at 0 by symmetry), (w1, theta1, w2, z_b), size 4. K = beam + foundation, C =
/// foundation dashpots, M = the beam's consistent mass (nothing on z_b). kind = SleeperBeam.
ElementMatrices sleeper_beam_element(const BeamSection& section, double length, double foundation_stiffness,
                                     double foundation_damping, bool centre_end);

/// The consistent foundation matrix k int N_w^T N_w dy (4 x 4 on (w1, theta1, w2, theta2),
/// column-major) of an element of length l: the paper's eq. (5) for an Euler-Bernoulli section.
std::array<double, 16> foundation_matrix(const BeamSection& section, double length,
                                         double foundation_stiffness);

}  // namespace dati::model
