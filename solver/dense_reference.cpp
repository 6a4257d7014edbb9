#include "solver/dense_reference.hpp"

#include <algorithm>
#include <random>
#include <stdexcept>

#include <Eigen/Cholesky>

namespace dati::solver {

void ElementListStream::add(const std::vector<DofIndex>& dofs, const std::vector<double>& values) {
  const auto size = dofs.size();
  if (values.size() != size * size) {
    throw std::invalid_argument("ElementListStream::add: " + std::to_string(size) + " DOFs need " +
                                std::to_string(size * size) + " values, got " +
                                std::to_string(values.size()));
  }
  sizes_.push_back(static_cast<int>(size));
  dofs_.insert(dofs_.end(), dofs.begin(), dofs.end());
  values_.insert(values_.end(), values.begin(), values.end());
  dof_offsets_.push_back(static_cast<std::int64_t>(dofs_.size()));
  value_offsets_.push_back(static_cast<std::int64_t>(values_.size()));
}

void ElementListStream::add(const std::vector<DofIndex>& dofs, const Eigen::MatrixXd& values) {
  add(dofs, std::vector<double>(values.data(), values.data() + values.size()));
}

void ElementListStream::for_each(const std::function<void(const StreamElement&)>& visit) const {
  for (std::size_t e = 0; e < sizes_.size(); ++e) {
    StreamElement element;
    element.size = sizes_[e];
    element.dofs = dofs_.data() + dof_offsets_[e];
    element.values = values_.data() + value_offsets_[e];
    element.ordinal = static_cast<std::int64_t>(e);
    visit(element);
  }
}

std::string ElementListStream::describe_dof(DofIndex dof) const {
  if (dof >= 0 && static_cast<std::size_t>(dof) < names_.size()) return names_[static_cast<std::size_t>(dof)];
  return MatrixStream::describe_dof(dof);
}

Eigen::MatrixXd assemble_dense(const MatrixStream& matrix) {
  const DofIndex n = matrix.dof_count();
  Eigen::MatrixXd dense = Eigen::MatrixXd::Zero(n, n);
  matrix.for_each([&](const StreamElement& element) {
    for (int b = 0; b < element.size; ++b) {
      for (int a = 0; a < element.size; ++a) {
        dense(element.dofs[a], element.dofs[b]) += element.values[a + b * element.size];
      }
    }
  });
  return dense;
}

Eigen::MatrixXd dense_ldlt_solve(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  Eigen::LDLT<Eigen::MatrixXd> ldlt(a);
  if (ldlt.info() != Eigen::Success) throw std::runtime_error("dense_ldlt_solve: LDLT failed");
  return ldlt.solve(b);
}

namespace {

/// Euler-Bernoulli beam element (w1, theta1, w2, theta2), bending stiffness ei, length l, plus a
/// lumped diagonal "mass" term: what an effective stiffness K + a0 M looks like in O(1) units.
Eigen::MatrixXd beam_element(double ei, double l, double mass) {
  Eigen::MatrixXd k(4, 4);
  const double c = ei / (l * l * l);
  k << 12, 6 * l, -12, 6 * l,               //
      6 * l, 4 * l * l, -6 * l, 2 * l * l,  //
      -12, -6 * l, 12, -6 * l,              //
      6 * l, 2 * l * l, -6 * l, 4 * l * l;
  k *= c;
  k(0, 0) += mass;
  k(1, 1) += mass * l * l / 12.0;
  k(2, 2) += mass;
  k(3, 3) += mass * l * l / 12.0;
  return k;
}

/// A spring of stiffness s between two DOFs.
Eigen::MatrixXd spring(double s) {
  Eigen::MatrixXd k(2, 2);
  k << s, -s, -s, s;
  return k;
}

}  // namespace

ElementListStream make_chain_stream(std::int64_t cells, int section_dofs, unsigned seed) {
  if (cells < 1 || section_dofs < 2) {
    throw std::invalid_argument("make_chain_stream: need cells >= 1 and section_dofs >= 2, got " +
                                std::to_string(cells) + ", " + std::to_string(section_dofs));
  }
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> spread(0.8, 1.25);
  ElementListStream stream(cells * section_dofs);
  std::vector<std::string> names;
  for (std::int64_t c = 0; c < cells; ++c) {
    for (int d = 0; d < section_dofs; ++d)
      names.push_back("cell " + std::to_string(c) + " dof " + std::to_string(d));
  }
  stream.set_dof_names(std::move(names));
  const auto dof = [&](std::int64_t cell, int k) { return cell * section_dofs + k; };
  for (std::int64_t c = 0; c < cells; ++c) {
    // Support chain under the section: w (dof 0) - z_2 - ... - z_last - ground, each z with a
    // diagonal mass term. A one-DOF-wide support for section_dofs == 2: a foundation spring on w.
    std::vector<DofIndex> support{dof(c, 0)};
    for (int k = 2; k < section_dofs; ++k) support.push_back(dof(c, k));
    const auto m = static_cast<Eigen::Index>(support.size());
    Eigen::MatrixXd chain = Eigen::MatrixXd::Zero(m, m);
    for (Eigen::Index k = 0; k + 1 < m; ++k) chain.block(k, k, 2, 2) += spring(spread(random));
    chain(m - 1, m - 1) += spread(random);  // to ground
    for (Eigen::Index k = 1; k < m; ++k) chain(k, k) += 0.5 * spread(random);
    stream.add(support, chain);
    if (c > 0 && section_dofs > 2) {  // shear coupling of the last support DOFs of neighbours
      stream.add({dof(c - 1, section_dofs - 1), dof(c, section_dofs - 1)}, spring(0.3 * spread(random)));
    }
    if (c + 1 < cells) {
      stream.add({dof(c, 0), dof(c, 1), dof(c + 1, 0), dof(c + 1, 1)},
                 beam_element(spread(random), 1.0, 0.5 * spread(random)));
    } else {  // a rotational spring holds the last rotation
      stream.add({dof(c, 1)}, Eigen::MatrixXd::Constant(1, 1, spread(random)));
    }
  }
  return stream;
}

ElementListStream make_random_mesh_stream(DofIndex n, int max_size, unsigned seed) {
  if (n < 1 || max_size < 1) {
    throw std::invalid_argument("make_random_mesh_stream: need n >= 1 and max_size >= 1, got " +
                                std::to_string(n) + ", " + std::to_string(max_size));
  }
  std::mt19937 random(seed);
  ElementListStream stream(n);
  std::vector<bool> covered(static_cast<std::size_t>(n), false);
  std::vector<DofIndex> window;
  std::int64_t width = 3;
  constexpr std::int64_t kMaxWidth = 40;
  DofIndex low = 0;
  while (low < n) {
    // The window [low, low + width) sweeps along the DOFs; its width random-walks in [1, kMaxWidth],
    // so the frontal solver's front grows and shrinks.
    width = std::clamp<std::int64_t>(width + std::uniform_int_distribution<int>(-3, 3)(random), 1, kMaxWidth);
    const DofIndex high = std::min<DofIndex>(n, low + width);
    window.clear();
    for (DofIndex d = low; d < high; ++d) window.push_back(d);
    const int size = std::min<int>(std::uniform_int_distribution<int>(1, max_size)(random),
                                   static_cast<int>(window.size()));
    std::vector<DofIndex> dofs;
    for (int k = 0; k < size; ++k) {  // partial Fisher-Yates: distinct DOFs in random order
      const auto pick =
          std::uniform_int_distribution<std::size_t>(static_cast<std::size_t>(k), window.size() - 1)(random);
      std::swap(window[static_cast<std::size_t>(k)], window[pick]);
      dofs.push_back(window[static_cast<std::size_t>(k)]);
      covered[static_cast<std::size_t>(window[static_cast<std::size_t>(k)])] = true;
    }
    Eigen::MatrixXd g(size, size);
    std::uniform_real_distribution<double> entry(-1.0, 1.0);
    for (Eigen::Index i = 0; i < g.size(); ++i) g.data()[i] = entry(random);
    Eigen::MatrixXd element = g * g.transpose() + 0.1 * Eigen::MatrixXd::Identity(size, size);
    element = (0.5 * (element + element.transpose())).eval();  // exactly symmetric (a + b == b + a)
    stream.add(dofs, element);
    low += std::uniform_int_distribution<int>(0, 1)(random);
  }
  for (DofIndex d = 0; d < n; ++d) {
    if (!covered[static_cast<std::size_t>(d)]) stream.add({d}, Eigen::MatrixXd::Constant(1, 1, 1.0));
  }
  return stream;
}

}  // namespace dati::solver
