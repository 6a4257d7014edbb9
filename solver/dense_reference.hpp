#pragma once
// Reference material for checking the linear solvers: an element stream held in memory, its dense
// assembly, and two families of SPD test matrices (track-like chains and random element meshes).
// Dense means O(n^2) memory: for small n only (tests, a few thousand DOFs at most).

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "solver/linear_solver.hpp"

namespace dati::solver {

/// A MatrixStream that owns its elements (DOF lists and dense symmetric matrices), replayed in the
/// order they were added. Contiguous storage: adding allocates, streaming does not.
class ElementListStream : public MatrixStream {
 public:
  explicit ElementListStream(DofIndex dof_count) : dof_count_(dof_count) {}

  /// values: size x size column-major, symmetric (both triangles). Not checked here: the solvers
  /// validate the DOF range.
  void add(const std::vector<DofIndex>& dofs, const std::vector<double>& values);
  void add(const std::vector<DofIndex>& dofs, const Eigen::MatrixXd& values);

  DofIndex dof_count() const override { return dof_count_; }
  void for_each(const std::function<void(const StreamElement&)>& visit) const override;
  std::string describe_dof(DofIndex dof) const override;

  std::int64_t element_count() const { return static_cast<std::int64_t>(sizes_.size()); }
  /// Optional names for describe_dof, e.g. "node 3 rotation"; default "DOF i".
  void set_dof_names(std::vector<std::string> names) { names_ = std::move(names); }

 private:
  DofIndex dof_count_;
  std::vector<int> sizes_;
  std::vector<std::int64_t> dof_offsets_{0};
  std::vector<std::int64_t> value_offsets_{0};
  std::vector<DofIndex> dofs_;
  std::vector<double> values_;
  std::vector<std::string> names_;
};

/// The assembled matrix of a stream, dense n x n.
Eigen::MatrixXd assemble_dense(const MatrixStream& matrix);

/// Solves A X = B with Eigen's dense LDL^T (LDLT, diagonal pivoting); B is n x k.
Eigen::MatrixXd dense_ldlt_solve(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b);

/// A track-like chain: `cells` repetitions of a cross-section of `section_dofs` DOFs (>= 2), each
/// cross-section coupled to the next by a beam-like element over 2 + 2 DOFs and held by a
/// spring-chain support element over the remaining DOFs, SPD with a condition number that stays
/// moderate (diagonally dominant foundation). Values are reproducible from `seed`.
ElementListStream make_chain_stream(std::int64_t cells, int section_dofs, unsigned seed);

/// A random element mesh on n DOFs: elements of random size 1..max_size over random, overlapping
/// DOF sets drawn from a window that sweeps along the DOFs with a random width, so the front grows
/// and shrinks; every element matrix is G G^T + shift I (SPD), every DOF is covered.
ElementListStream make_random_mesh_stream(DofIndex n, int max_size, unsigned seed);

}  // namespace dati::solver
