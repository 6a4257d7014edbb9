#pragma once
// The BLAS libraries' threads: dati's own kernels do a run's work, so the BLAS (OpenBLAS, under
// CHOLMOD and LAPACK) runs on one thread unless the user chose a count.

namespace dati::solver {

/// Unless OPENBLAS_NUM_THREADS, GOTO_NUM_THREADS or OMP_NUM_THREADS is set: sets OpenBLAS to one
/// thread and stops its workers (it starts them when it is loaded, and they spin for a while waiting
/// for work: +50 % CPU on a default run, measured). `library` is a dlopen handle whose dependencies
/// are searched, or RTLD_DEFAULT for what the process has loaded. Looked up by name, so that a
/// reference BLAS, which has neither function, needs nothing.
void keep_blas_on_one_thread(void* library);

}  // namespace dati::solver
