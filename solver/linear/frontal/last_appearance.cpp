#include "solver/linear/frontal/last_appearance.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace dati::solver::frontal {
namespace {

void validate_element(const StreamElement& element, DofIndex n) {
  if (element.size < 0) {
    throw std::invalid_argument("stream element " + std::to_string(element.ordinal) + " has size " +
                                std::to_string(element.size));
  }
  for (int a = 0; a < element.size; ++a) {
    const DofIndex dof = element.dofs[a];
    if (dof < 0 || dof >= n) {
      throw std::invalid_argument("stream element " + std::to_string(element.ordinal) + " names DOF " +
                                  std::to_string(dof) + ", outside [0, " + std::to_string(n) + ")");
    }
    for (int b = 0; b < a; ++b) {
      if (element.dofs[b] == dof) {
        throw std::invalid_argument("stream element " + std::to_string(element.ordinal) + " names DOF " +
                                    std::to_string(dof) + " twice");
      }
    }
  }
}

}  // namespace

void find_last_appearances(const MatrixStream& matrix, DofIndex window, LastAppearances& out) {
  // One window of DOFs per pass: last[d - low] = 1 + bit index of DOF d's last appearance in the
  // element bit array (0 = not seen).
  const DofIndex n = matrix.dof_count();
  std::vector<std::uint64_t> last;
  out.missing_dof = -1;
  out.max_element_size = 0;
  bool first_pass = true;
  for (DofIndex low = 0; first_pass || low < n; low += window) {
    const DofIndex high = std::min(n, low + window);
    last.assign(static_cast<std::size_t>(high - low), 0);
    std::uint64_t bit = 0;
    std::int64_t elements = 0;
    std::uint64_t fingerprint = kFingerprintSeed;
    matrix.for_each([&](const StreamElement& element) {
      if (first_pass) {
        validate_element(element, n);
        out.max_element_size = std::max(out.max_element_size, static_cast<std::size_t>(element.size));
      }
      fingerprint = fold_structure(fingerprint, element);
      for (int p = 0; p < element.size; ++p) {
        const DofIndex dof = element.dofs[p];
        if (dof >= low && dof < high)
          last[static_cast<std::size_t>(dof - low)] = bit + static_cast<std::uint64_t>(p) + 1;
      }
      bit += 8 * bit_bytes(element.size);
      ++elements;
    });
    if (first_pass) {
      out.bits.assign(static_cast<std::size_t>(bit / 8), 0);
      out.element_count = elements;
      out.structure_fingerprint = fingerprint;
    } else if (fingerprint != out.structure_fingerprint) {
      throw std::logic_error("FrontalSolver: the element stream changed between two passes of analyze");
    }
    for (DofIndex dof = low; dof < high; ++dof) {
      const std::uint64_t code = last[static_cast<std::size_t>(dof - low)];
      if (code == 0) {
        if (out.missing_dof < 0) out.missing_dof = dof;
      } else {
        out.bits[static_cast<std::size_t>((code - 1) / 8)] |=
            static_cast<std::uint8_t>(1u << ((code - 1) % 8));
      }
    }
    first_pass = false;
  }
}

}  // namespace dati::solver::frontal
