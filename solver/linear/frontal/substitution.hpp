#pragma once
// The substitution driver: forward and backward passes over a sealed frontal factor for k
// right-hand sides at once, in core or out of core (the store decides where the records are; the
// passes see the same bytes). b is n x k (or |W| x k for a window) row-major with row stride
// `stride`, overwritten by the solution.

#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "model/conventions.hpp"
#include "scratch/record_store.hpp"
#include "solver/linear/frontal/window_index.hpp"

namespace dati::solver::frontal {

/// Work arrays of the passes, reused from call to call (no allocation after the first call with k).
struct SolveWorkspace {
  /// The batch starts of a forward pass, popped by the backward one: sized by analyze to the
  /// factor's batches (the most a pass visits).
  std::vector<std::uint32_t> batch_starts;
  std::vector<double> columns;  ///< k doubles, for k > 8 (the run-time-k kernels)
};

/// The full solve: forward over the records in order, backward in reverse. Throws
/// scratch::ScratchError from the store (a failed read or checksum).
void substitute(scratch::RecordStore& store, double* b, Eigen::Index stride, Eigen::Index k,
                SolveWorkspace& workspace);

/// The windowed solve on W = [first, high) (docs/solvers.md "Windowed solves"): b's row r is DOF
/// first + r. Reads only the records whose groups hold a pivot in W (store.read_at), each at most once
/// per pass and the one where the passes meet once; records_read grows by each read. For W = [0, n)
/// the operations of substitute(), in the same order. Throws scratch::ScratchError from the store.
void substitute_window(scratch::RecordStore& store, const WindowIndex& index, double* b, Eigen::Index stride,
                       Eigen::Index k, DofIndex first, DofIndex high, SolveWorkspace& workspace,
                       std::uint64_t& records_read);

}  // namespace dati::solver::frontal
