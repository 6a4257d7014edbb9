#pragma once
// The numerical factorization of the frontal solver: each stream element is assembled into a dense
// front of max_front^2 doubles; after it, the DOFs whose last appearance it was are eliminated at
// once (a batch, in the element's DOF order) with elimination_kernels.hpp, and the batch is written
// into the current factor record (factor_format.hpp), a store record reserved with its planned size
// and written in place. Each batch is also entered into the window index. The global matrix never
// exists.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "scratch/record_store.hpp"
#include "solver/linear/frontal/last_appearance.hpp"
#include "solver/linear/frontal/window_index.hpp"
#include "solver/linear_solver.hpp"

namespace dati::solver::frontal {

/// What factorize needs from analyze (views; they must outlive the run).
struct FactorPlan {
  const LastAppearances* last = nullptr;
  const std::vector<std::uint32_t>* chunk_sizes = nullptr;  ///< planned bytes of each record
  std::size_t chunk_capacity = 0;                           ///< bytes of one record
};

class Factorizer {
 public:
  /// For fronts of up to max_front DOFs and elements of up to max_element_size DOFs; the front's
  /// memory is allocated by the first run and reused by the later ones.
  Factorizer(std::size_t max_front, std::size_t max_element_size);
  ~Factorizer();
  Factorizer(const Factorizer&) = delete;
  Factorizer& operator=(const Factorizer&) = delete;

  /// Eliminates the stream into `store` (empty, with room for the planned records) and builds
  /// `index` (cleared by the caller). factor_bytes grows by each record's bytes as it is finished.
  /// Throws NonPositivePivot naming the DOF and the stream element; std::logic_error when the stream's
  /// structure differs from the plan's; scratch::ScratchError from the store. The store is not sealed.
  void run(const MatrixStream& matrix, const FactorPlan& plan, scratch::RecordStore& store,
           WindowIndex& index, std::uint64_t& factor_bytes);

  /// The front's state during a run (defined with the run).
  struct Front;

 private:
  std::unique_ptr<Front> front_;
};

}  // namespace dati::solver::frontal
