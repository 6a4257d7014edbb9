// dati: dynamic analysis of train-track interaction. Thin entry point; everything is in io/cli.
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "io/cli.hpp"

int main(int argc, char** argv) {
  try {
    const std::vector<std::string> arguments(argv + 1, argv + argc);
    return dati::io::run_cli(arguments, std::cout, std::cerr);
  } catch (...) {
    return dati::io::report_failure(std::current_exception(), std::cerr);
  }
}
