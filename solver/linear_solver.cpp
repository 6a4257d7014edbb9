#include "solver/linear_solver.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "solver/band_solver.hpp"
#include "solver/cholmod_solver.hpp"
#include "solver/frontal_solver.hpp"

namespace dati::solver {
namespace {

std::string pivot_message(DofIndex dof, double pivot, const std::string& what_dof, std::int64_t element) {
  char value[32];
  std::snprintf(value, sizeof value, "%.6g", pivot);
  std::string message = std::string(std::isfinite(pivot) ? "non-positive" : "non-finite") + " pivot " +
                        value + " at DOF " + std::to_string(dof);
  if (!what_dof.empty() && what_dof != "DOF " + std::to_string(dof)) message += " (" + what_dof + ")";
  if (element >= 0) message += ", eliminated after stream element " + std::to_string(element);
  return message;
}

}  // namespace

NonPositivePivot::NonPositivePivot(DofIndex dof, double pivot, const std::string& what_dof)
    : std::runtime_error(pivot_message(dof, pivot, what_dof, -1)), dof_(dof), pivot_(pivot) {}

NonPositivePivot::NonPositivePivot(DofIndex dof, double pivot, const std::string& what_dof,
                                   std::int64_t element)
    : std::runtime_error(pivot_message(dof, pivot, what_dof, element)),
      dof_(dof),
      pivot_(pivot),
      element_(element) {}

void check_window(const char* who, DofIndex first, Eigen::Index rows, DofIndex n) {
  if (first < 0 || rows > n - first) {
    throw std::invalid_argument(std::string(who) + ": window [" + std::to_string(first) + ", " +
                                std::to_string(first + rows) + ") outside the matrix's " + std::to_string(n) +
                                " DOFs");
  }
}

void record_window(SolverStatistics& statistics, DofIndex low, DofIndex high) {
  if (high <= low) return;
  statistics.lowest_dof_solved =
      statistics.lowest_dof_solved < 0 ? low : std::min(statistics.lowest_dof_solved, low);
  statistics.highest_dof_solved = std::max(statistics.highest_dof_solved, high - 1);
}

void LinearSolver::solve_window(Eigen::Ref<RhsMatrix> rhs, DofIndex first) {
  const DofIndex n = statistics().dofs;
  check_window("solve_window", first, rhs.rows(), n);
  // The reference: the whole system in a temporary, b zero outside the window.
  RhsMatrix full = RhsMatrix::Zero(n, rhs.cols());
  full.middleRows(first, rhs.rows()) = rhs;
  solve(full);
  rhs = full.middleRows(first, rhs.rows());
}

std::unique_ptr<LinearSolver> make_linear_solver(const model::SolverParams& params) {
  switch (params.type) {
    case model::SolverType::Band:
      return std::make_unique<BandSolver>();
    case model::SolverType::Cholmod:
      return std::make_unique<CholmodSolver>();
    case model::SolverType::Frontal:
      break;
  }
  FrontalOptions options;
  options.scratch_dir = params.scratch_dir;
  options.memory_budget = params.memory_budget;
  return std::make_unique<FrontalSolver>(options);
}

}  // namespace dati::solver
