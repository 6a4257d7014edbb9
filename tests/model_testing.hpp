#pragma once
// Test support for the model tests: assembly of a Track's element stream into Eigen matrices (the
// solver library is not used by model tests), and the track configurations the tests share.

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <cmath>
#include <vector>

#include "model/track.hpp"

namespace dati::model::testing {

struct SparseSystem {
  Eigen::SparseMatrix<double> K, C, M;
};

/// K, C and M of the whole track, assembled from for_each_element.
inline SparseSystem assemble(const Track& track) {
  const auto n = static_cast<Eigen::Index>(track.dofs().size());
  std::vector<Eigen::Triplet<double>> k, c, m;
  track.for_each_element([&](const ElementView& view) {
    const ElementMatrices& e = *view.matrices;
    for (int i = 0; i < view.size; ++i) {
      for (int j = 0; j < view.size; ++j) {
        const auto row = static_cast<Eigen::Index>(view.dofs[static_cast<std::size_t>(i)]);
        const auto col = static_cast<Eigen::Index>(view.dofs[static_cast<std::size_t>(j)]);
        if (e.K(i, j) != 0.0) k.emplace_back(row, col, e.K(i, j));
        if (e.C(i, j) != 0.0) c.emplace_back(row, col, e.C(i, j));
        if (e.M(i, j) != 0.0) m.emplace_back(row, col, e.M(i, j));
      }
    }
  });
  SparseSystem system;
  system.K.resize(n, n);
  system.C.resize(n, n);
  system.M.resize(n, n);
  system.K.setFromTriplets(k.begin(), k.end());
  system.C.setFromTriplets(c.begin(), c.end());
  system.M.setFromTriplets(m.begin(), m.end());
  return system;
}

/// The largest entry of |a - b| over the largest of |b|.
inline double max_relative_difference(const Eigen::SparseMatrix<double>& a,
                                      const Eigen::SparseMatrix<double>& b) {
  const Eigen::MatrixXd da(a), db(b);
  return (da - db).cwiseAbs().maxCoeff() / db.cwiseAbs().maxCoeff();
}

/// Static deflection K u = f of the track (sparse LDL^T).
inline Eigen::VectorXd solve_static(const Track& track, const Eigen::VectorXd& load) {
  const SparseSystem system = assemble(track);
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(system.K);
  if (ldlt.info() != Eigen::Success) return Eigen::VectorXd();
  return ldlt.solve(load);
}

/// The rail of the Hetényi references (EI = 2.1e11 x 3.055e-5 N m^2; shear data of UIC60 for Timoshenko)
/// on discrete supports at spacing a whose support chain has series stiffness k a: three equal springs
/// of 3 k a each (pad, ballast, formation), so that the discrete supports approximate the continuous
/// Winkler foundation k (N/m^2). The rail's mass and the support masses are irrelevant to statics.
inline Config winkler_config(double k, double spacing, std::int64_t sleepers, BeamTheory beam) {
  Config config;
  config.track.sleepers = sleepers;
  config.track.sleeper_spacing = spacing;
  config.track.elements_per_bay = 1;
  config.track.ends = TrackEnds::SemiInfinite;
  config.rail.beam = beam;
  config.rail.youngs_modulus = 2.1e11;
  config.rail.second_moment = 3055e-8;
  config.rail.shear_modulus = 81e9;
  config.rail.area = 76.9e-4;
  config.rail.shear_coefficient = 0.4;
  config.rail.mass_per_length = 60.37;
  const double support = k * spacing;
  config.pad.stiffness = config.ballast.stiffness = config.formation.stiffness = 3.0 * support;
  return config;
}

}  // namespace dati::model::testing
