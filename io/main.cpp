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
#include "solver/blas_threads.hpp"

namespace {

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
  // A BLAS loaded at start (one linked in): one thread (solver/blas_threads.hpp).
  dati::solver::keep_blas_on_one_thread(RTLD_DEFAULT);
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
