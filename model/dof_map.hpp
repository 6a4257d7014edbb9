#pragma once
// The numbering of the track's degrees of freedom, along the track so that a frontal or band solver
// keeps a front a cross-section wide whatever the track length.
//
// For each support i = 0 .. sleepers-1, in this order:
//   the rail node over sleeper i: deflection w, rotation theta;
//   the sleeper's DOFs (rigid sleeper: one, its vertical displacement under the rail seat);
//   the ballast mass z_b;
//   then, for i < sleepers-1, the rail nodes strictly inside bay i (elements_per_bay - 1 of them),
//   each w then theta.
// Rail nodes are counted from 0 at x = 0 (over sleeper 0); node n is at x = n * spacing / elements_per_bay.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "model/conventions.hpp"

namespace dati::model {

class DofMap {
 public:
  /// sleepers >= 2, elements_per_bay >= 1, sleeper_dofs >= 1 (1 for a rigid sleeper).
  DofMap(std::int64_t sleepers, int elements_per_bay, int sleeper_dofs = 1);
  /// The same with a name for each of the sleeper's DOFs (size sleeper_dofs), which describe()
  /// appends to "sleeper i " (e.g. "sleeper 7 rail seat deflection (y = 0.5 m)"); throws
  /// std::invalid_argument when the sizes differ.
  DofMap(std::int64_t sleepers, int elements_per_bay, int sleeper_dofs,
         std::vector<std::string> sleeper_dof_names);

  DofIndex size() const { return size_; }
  std::int64_t sleepers() const { return sleepers_; }
  int elements_per_bay() const { return elements_per_bay_; }
  int sleeper_dofs() const { return sleeper_dofs_; }
  std::int64_t rail_nodes() const { return (sleepers_ - 1) * elements_per_bay_ + 1; }
  std::int64_t rail_node_of_sleeper(std::int64_t sleeper) const { return sleeper * elements_per_bay_; }

  DofIndex rail_deflection(std::int64_t node) const;
  DofIndex rail_rotation(std::int64_t node) const { return rail_deflection(node) + 1; }
  /// The sleeper DOF under the rail seat of sleeper i (rigid sleeper: its only DOF; flexible
  /// sleeper: the rail seat's deflection, where the pad connects, which is sleeper_dof(i, 0)).
  DofIndex sleeper(std::int64_t i) const { return support_first(i) + 2; }
  /// k-th DOF of sleeper i (0 <= k < sleeper_dofs), for the flexible sleeper (model/sleeper_beam.hpp
  /// gives the layout: k = 0 the rail seat, then node by node from the sleeper end).
  DofIndex sleeper_dof(std::int64_t i, int k) const { return support_first(i) + 2 + k; }
  DofIndex ballast(std::int64_t i) const { return support_first(i) + 2 + sleeper_dofs_; }

  /// What a DOF is, for messages: "rail node 3 deflection (x = 0.825 m)", "sleeper 7", "ballast 2".
  /// Rail nodes at x = node * sleeper_spacing / elements_per_bay.
  std::string describe(DofIndex dof, double sleeper_spacing) const;
  /// Rail nodes at x = rail_node_x(node) (a track whose spacing varies).
  std::string describe(DofIndex dof, const std::function<double(std::int64_t)>& rail_node_x) const;

 private:
  DofIndex support_first(std::int64_t i) const { return i * stride_; }

  std::int64_t sleepers_;
  int elements_per_bay_;
  int sleeper_dofs_;
  DofIndex stride_;  ///< DOFs per support plus its bay
  DofIndex size_;
  std::vector<std::string> sleeper_dof_names_;  ///< empty: "sleeper i" / "sleeper i DOF k"
};

}  // namespace dati::model
