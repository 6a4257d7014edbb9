#include "solver/track_matrix.hpp"

namespace dati::solver {

TrackMatrixStream::TrackMatrixStream(const model::Track& track, double stiffness_coef, double damping_coef,
                                     double mass_coef)
    : track_(track), stiffness_coef_(stiffness_coef), damping_coef_(damping_coef), mass_coef_(mass_coef) {
  const auto& prototypes = track.prototypes();
  combined_.resize(prototypes.size());
  for (std::size_t id = 0; id < prototypes.size(); ++id) combine(prototypes[id], combined_[id]);
}

void TrackMatrixStream::combine(
    const model::ElementMatrices& element,
    std::array<double, model::kMaxElementDofs * model::kMaxElementDofs>& out) const {
  const auto entries = static_cast<std::size_t>(element.size) * static_cast<std::size_t>(element.size);
  out.fill(0.0);
  // Evaluated entry by entry in one fixed order, so a symmetric K, C, M give an exactly symmetric A.
  for (std::size_t e = 0; e < entries; ++e) {
    out[e] = stiffness_coef_ * element.stiffness[e] + damping_coef_ * element.damping[e] +
             mass_coef_ * element.mass[e];
  }
}

DofIndex TrackMatrixStream::dof_count() const {
  return track_.dofs().size();
}

void TrackMatrixStream::for_each(const std::function<void(const StreamElement&)>& visit) const {
  std::int64_t ordinal = 0;
  std::array<double, model::kMaxElementDofs * model::kMaxElementDofs> own{};  // an element of its own
  track_.for_each_element([&](const model::ElementView& view) {
    StreamElement element;
    element.size = view.size;
    element.dofs = view.dofs.data();
    if (view.prototype >= 0) {
      element.values = combined_[static_cast<std::size_t>(view.prototype)].data();
    } else {
      combine(*view.matrices, own);
      element.values = own.data();
    }
    element.ordinal = ordinal++;
    visit(element);
  });
}

std::string TrackMatrixStream::describe_dof(DofIndex dof) const {
  return track_.describe(dof);
}

}  // namespace dati::solver
