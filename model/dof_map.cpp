#include "model/dof_map.hpp"

#include <cassert>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "model/input_error.hpp"

namespace dati::model {

DofMap::DofMap(std::int64_t sleepers, int elements_per_bay, int sleeper_dofs)
    : sleepers_(sleepers), elements_per_bay_(elements_per_bay), sleeper_dofs_(sleeper_dofs) {
  if (sleepers < 2) {
    throw InputError("track.sleepers", std::to_string(sleepers), "the DOF map needs at least 2 sleepers");
  }
  if (elements_per_bay < 1) {
    throw InputError("track.elements_per_bay", std::to_string(elements_per_bay), "must be at least 1");
  }
  if (sleeper_dofs < 1) {
    throw std::invalid_argument("sleeper DOFs = " + std::to_string(sleeper_dofs) + ": must be at least 1");
  }
  // Per support: rail node (w, theta), the sleeper's DOFs, the ballast mass; then the bay's interior
  // rail nodes (w, theta each). The last support has no bay after it.
  const DofIndex support_dofs = 2 + sleeper_dofs + 1;
  stride_ = support_dofs + 2 * static_cast<DofIndex>(elements_per_bay - 1);
  size_ = (sleepers - 1) * stride_ + support_dofs;
}

DofMap::DofMap(std::int64_t sleepers, int elements_per_bay, int sleeper_dofs,
               std::vector<std::string> sleeper_dof_names)
    : DofMap(sleepers, elements_per_bay, sleeper_dofs) {
  if (static_cast<int>(sleeper_dof_names.size()) != sleeper_dofs) {
    throw std::invalid_argument("DofMap: " + std::to_string(sleeper_dof_names.size()) +
                                " sleeper DOF names for " + std::to_string(sleeper_dofs) + " sleeper DOFs");
  }
  sleeper_dof_names_ = std::move(sleeper_dof_names);
}

DofIndex DofMap::rail_deflection(std::int64_t node) const {
  assert(node >= 0 && node < rail_nodes());
  const std::int64_t bay = node / elements_per_bay_;
  const std::int64_t inside = node % elements_per_bay_;  // 0: the node over sleeper `bay`
  if (inside == 0) return support_first(bay);
  return support_first(bay) + 2 + sleeper_dofs_ + 1 + 2 * (inside - 1);
}

std::string DofMap::describe(DofIndex dof, double sleeper_spacing) const {
  return describe(dof, [&](std::int64_t node) {
    return static_cast<double>(node) * sleeper_spacing / elements_per_bay_;
  });
}

std::string DofMap::describe(DofIndex dof, const std::function<double(std::int64_t)>& rail_node_x) const {
  std::ostringstream text;
  if (dof < 0 || dof >= size_) {
    text << "DOF " << dof << " (outside the track's " << size_ << " DOFs)";
    return text.str();
  }
  const std::int64_t support = dof / stride_;
  const DofIndex offset = dof - support_first(support);
  const DofIndex support_dofs = 2 + sleeper_dofs_ + 1;
  auto rail = [&](std::int64_t node, bool rotation) {
    const double x = rail_node_x(node);
    text << "rail node " << node << (rotation ? " rotation" : " deflection") << " (x = " << x << " m)";
  };
  if (offset < 2) {
    rail(rail_node_of_sleeper(support), offset == 1);
  } else if (offset < 2 + sleeper_dofs_) {
    text << "sleeper " << support;
    if (!sleeper_dof_names_.empty()) {
      text << ' ' << sleeper_dof_names_[static_cast<std::size_t>(offset - 2)];
    } else if (sleeper_dofs_ > 1) {
      text << " DOF " << (offset - 2);
    }
  } else if (offset == 2 + sleeper_dofs_) {
    text << "ballast " << support;
  } else {
    const DofIndex interior = offset - support_dofs;  // 0, 1 = first interior node's w, theta
    rail(rail_node_of_sleeper(support) + 1 + interior / 2, interior % 2 == 1);
  }
  return text.str();
}

}  // namespace dati::model
