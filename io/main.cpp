// dati: dynamic analysis of train-track interaction. Thin entry point; everything is in io/cli.
#include <hdf5.h>
#include <unistd.h>

#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "io/cli.hpp"

int main(int argc, char** argv) {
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
