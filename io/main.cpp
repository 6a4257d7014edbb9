// dati: dynamic analysis of train-track interaction. Thin entry point; everything is in io/cli.
#include <dlfcn.h>
#include <hdf5.h>
#include <malloc.h>
#include <unistd.h>

#include <cstdlib>

#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "io/cli.hpp"

namespace {

/// dati's own kernels do the work of a run; the BLAS (OpenBLAS, under CHOLMOD and LAPACK) runs on one
/// thread unless the user chose a count (OPENBLAS_NUM_THREADS, GOTO_NUM_THREADS, OMP_NUM_THREADS).
/// OpenBLAS starts its worker threads when it is loaded, before main, and they spin for a while
/// waiting for work (measured: +50 % CPU on a default run); they are stopped here. Looked up by
/// name, so that a reference BLAS, which has neither function, needs nothing.
void keep_blas_on_one_thread() {
  for (const char* chosen : {"OPENBLAS_NUM_THREADS", "GOTO_NUM_THREADS", "OMP_NUM_THREADS"})
    if (std::getenv(chosen)) return;
  if (void* set = ::dlsym(RTLD_DEFAULT, "openblas_set_num_threads")) reinterpret_cast<void (*)(int)>(set)(1);
  if (void* stop = ::dlsym(RTLD_DEFAULT, "blas_thread_shutdown_")) reinterpret_cast<int (*)()>(stop)();
}

/// A run frees and allocates the same few hundred KiB again and again (HDF5's chunk and conversion
/// buffers, deflate's state per chunk): with glibc's default trim threshold (128 KiB) each free gave
/// the pages back and each allocation faulted them in again (measured: 10 700 page faults and 1 300
/// brk calls on a 10 000-step run; 3 100 with this). Freed heap up to 32 MiB is kept; blocks of
/// 32 MiB or more (a long track's factor buffers) are still mapped and unmapped on their own.
void keep_freed_heap() {
  mallopt(M_TRIM_THRESHOLD, 32 << 20);
  mallopt(M_TOP_PAD, 1 << 20);
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
}

}  // namespace

int main(int argc, char** argv) {
  keep_blas_on_one_thread();
  keep_freed_heap();
  // No HDF5 clean-up at exit: every file is closed explicitly, and HDF5 1.10 crashes in its exit
  // handler on a file whose close failed (a full disk). Must precede every other HDF5 call.
  H5dont_atexit();
  try {
    const std::vector<std::string> arguments(argv + 1, argv + argc);
    dati::io::CliEnvironment environment;
    environment.stderr_is_terminal = isatty(STDERR_FILENO) == 1;
    environment.handle_signals = true;
    environment.isolate_readers = true;
    return dati::io::run_cli(arguments, std::cout, std::cerr, environment);
  } catch (...) {
    return dati::io::report_failure(std::current_exception(), std::cerr);
  }
}
