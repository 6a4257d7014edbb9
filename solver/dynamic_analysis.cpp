// Placeholder until the dynamics helper replaces this file with the Newmark run.
#include "solver/analysis.hpp"

namespace dati::solver {

RunSummary run_dynamic_analysis(const model::Config&, const model::Track&, LinearSolver&, ResultSink&,
                                const RunControl&) {
  throw std::logic_error("the dynamic analysis is not implemented yet; use --analysis.type=static");
}

}  // namespace dati::solver
