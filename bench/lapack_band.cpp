#include "bench/lapack_band.hpp"

#include <algorithm>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <string>

// LAPACK's Fortran interface (LP64: 32-bit INTEGER), with gfortran's hidden length argument of the
// CHARACTER dummy (size_t since GCC 8).
extern "C" {
void dpbtrf_(const char* uplo, const int* n, const int* kd, double* ab, const int* ldab, int* info,
             std::size_t uplo_length);
void dpbtrs_(const char* uplo, const int* n, const int* kd, const int* nrhs, const double* ab,
             const int* ldab, double* b, const int* ldb, int* info, std::size_t uplo_length);
}

namespace dati::bench {
namespace {

int lapack_int(std::int64_t value, const char* what) {
  if (value < 0 || value > std::numeric_limits<int>::max()) {
    throw std::length_error(std::string(what) + " = " + std::to_string(value) +
                            " does not fit LAPACK's 32-bit INTEGER (at most 2147483647)");
  }
  return static_cast<int>(value);
}

}  // namespace

std::int64_t half_bandwidth(const solver::MatrixStream& matrix) {
  const DofIndex n = matrix.dof_count();
  std::int64_t kd = 0;
  matrix.for_each([&](const solver::StreamElement& element) {
    DofIndex low = n;
    DofIndex high = -1;
    for (int p = 0; p < element.size; ++p) {
      const DofIndex dof = element.dofs[p];
      if (dof < 0 || dof >= n) {
        throw std::invalid_argument("stream element " + std::to_string(element.ordinal) + " has DOF " +
                                    std::to_string(dof) + " outside [0, " + std::to_string(n) + ")");
      }
      low = std::min(low, dof);
      high = std::max(high, dof);
    }
    if (element.size > 0) kd = std::max<std::int64_t>(kd, high - low);
  });
  return kd;
}

LapackBandCholesky::LapackBandCholesky(const solver::MatrixStream& matrix)
    : matrix_(matrix), n_(matrix.dof_count()), kd_(bench::half_bandwidth(matrix)) {
  lapack_int(n_, "n");
  lapack_int((kd_ + 1) * n_, "(kd + 1) n");
  band_.resize(static_cast<std::size_t>((kd_ + 1) * n_));
}

void LapackBandCholesky::assemble(const solver::MatrixStream& matrix) {
  std::fill(band_.begin(), band_.end(), 0.0);
  const std::int64_t ldab = kd_ + 1;
  double* const ab = band_.data();
  matrix.for_each([&](const solver::StreamElement& element) {
    const int size = element.size;
    for (int q = 0; q < size; ++q) {
      const DofIndex j = element.dofs[q];
      for (int p = 0; p < size; ++p) {
        const DofIndex i = element.dofs[p];
        if (i < j) continue;  // lower triangle only; values are symmetric
        ab[(i - j) + j * ldab] += element.values[p + q * size];
      }
    }
  });
}

void LapackBandCholesky::factorize() {
  const int n = lapack_int(n_, "n");
  const int kd = lapack_int(kd_, "kd");
  const int ldab = kd + 1;
  int info = 0;
  dpbtrf_("L", &n, &kd, band_.data(), &ldab, &info, 1);
  if (info > 0) {
    // dpbtrf: the leading minor of order info is not positive definite.
    const DofIndex dof = info - 1;
    throw solver::NonPositivePivot(dof, band_[static_cast<std::size_t>(dof * ldab)],
                                   matrix_.describe_dof(dof));
  }
  if (info < 0)
    throw std::runtime_error("dpbtrf: argument " + std::to_string(-info) + " had an illegal value");
}

void LapackBandCholesky::solve(double* b, int nrhs) const {
  const int n = lapack_int(n_, "n");
  const int kd = lapack_int(kd_, "kd");
  lapack_int(n_ * nrhs, "n nrhs");
  const int ldab = kd + 1;
  int info = 0;
  dpbtrs_("L", &n, &kd, &nrhs, band_.data(), &ldab, b, &n, &info, 1);
  if (info != 0)
    throw std::runtime_error("dpbtrs: argument " + std::to_string(-info) + " had an illegal value");
}

double LapackBandCholesky::row_product(std::int64_t row, const double* x) const {
  const std::int64_t ldab = kd_ + 1;
  const double* const ab = band_.data();
  double sum = 0.0;
  // Row `row` left of the diagonal: A(row, j) = ab[(row - j) + j ldab], j = row - kd .. row.
  for (std::int64_t j = std::max<std::int64_t>(0, row - kd_); j <= row; ++j)
    sum += ab[(row - j) + j * ldab] * x[j];
  // Right of the diagonal by symmetry: A(row, i) = A(i, row) = ab[(i - row) + row ldab].
  const std::int64_t last = std::min<std::int64_t>(n_ - 1, row + kd_);
  for (std::int64_t i = row + 1; i <= last; ++i) sum += ab[(i - row) + row * ldab] * x[i];
  return sum;
}

}  // namespace dati::bench
