#include "solver/blas_threads.hpp"

#include <dlfcn.h>

#include <cstdlib>
#include <initializer_list>

namespace dati::solver {

void keep_blas_on_one_thread(void* library) {
  for (const char* chosen : {"OPENBLAS_NUM_THREADS", "GOTO_NUM_THREADS", "OMP_NUM_THREADS"})
    if (std::getenv(chosen)) return;
  if (void* set = ::dlsym(library, "openblas_set_num_threads")) reinterpret_cast<void (*)(int)>(set)(1);
  if (void* stop = ::dlsym(library, "blas_thread_shutdown_")) reinterpret_cast<int (*)()>(stop)();
}

}  // namespace dati::solver
