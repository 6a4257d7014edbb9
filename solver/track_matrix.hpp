#pragma once
// TrackMatrixStream: the track's element stream as a MatrixStream of the combination
//   A = stiffness_coef K + damping_coef C + mass_coef M
// (K alone: (1, 0, 0); Newmark's effective stiffness K + a0 M + a1 C: (1, a1, a0)).
// Each element prototype is combined once at construction; streaming hands out views of
// Track::for_each_element pointing at the combined prototypes: no allocation, no matrix copy per
// element. An element of its own (a support whose values vary along the track) is combined as it
// streams, into one buffer of the call. The Track must outlive the stream.

#include <array>
#include <vector>

#include "model/track.hpp"
#include "solver/linear_solver.hpp"

namespace dati::solver {

class TrackMatrixStream : public MatrixStream {
 public:
  TrackMatrixStream(const model::Track& track, double stiffness_coef, double damping_coef, double mass_coef);

  DofIndex dof_count() const override;
  void for_each(const std::function<void(const StreamElement&)>& visit) const override;
  /// "rail node 3 deflection (x = 0.825 m)", "sleeper 7", ... (model::DofMap::describe).
  std::string describe_dof(DofIndex dof) const override;

  const model::Track& track() const { return track_; }
  /// The combined matrix of prototype `id`, column-major size x size.
  const double* combined(std::int32_t id) const { return combined_[static_cast<std::size_t>(id)].data(); }

 private:
  void combine(const model::ElementMatrices& element,
               std::array<double, model::kMaxElementDofs * model::kMaxElementDofs>& out) const;

  const model::Track& track_;
  double stiffness_coef_, damping_coef_, mass_coef_;
  std::vector<std::array<double, model::kMaxElementDofs * model::kMaxElementDofs>> combined_;
};

}  // namespace dati::solver
