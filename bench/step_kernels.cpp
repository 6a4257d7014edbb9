// step_kernels: the two kernels of a time step on the track, timed alone (docs/performance.md, "The
// time step at the machine's limit"): the one-column solve (frontal or band, in core) and the fused
// advance pass (TrackStepper::advance: the Newmark update and the next right-hand side), on the
// track of an input, over every DOF.
//
//   step_kernels [FILE.ini] [--repeats=N] [--section.key=value ...]
//
// Prints one JSON object: DOFs, and the median and the best of 7 timings of N repeats each
// (microseconds per call) of the solve alone (on a copy of one right-hand side each time, the copy's
// time taken off) and of whole steps (solve, then advance) of a free vibration from a small
// displacement field; the advance pass is their difference.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "bench/input_source.hpp"
#include "io/config.hpp"
#include "model/track.hpp"
#include "solver/dynamic_system.hpp"
#include "solver/linear_solver.hpp"
#include "solver/newmark.hpp"

namespace {

using namespace dati;
using Clock = std::chrono::steady_clock;

/// Median and best of 7 timings of `repeats` calls of body, microseconds per call.
template <class Body>
std::pair<double, double> time_of(int repeats, Body&& body) {
  std::vector<double> samples;
  for (int sample = 0; sample < 7; ++sample) {
    const Clock::time_point start = Clock::now();
    for (int r = 0; r < repeats; ++r) body();
    samples.push_back(std::chrono::duration<double, std::micro>(Clock::now() - start).count() / repeats);
  }
  std::sort(samples.begin(), samples.end());
  return {samples[3], samples[0]};
}

}  // namespace

int main(int argc, char** argv) {
  try {
    std::string file;
    int repeats = 2000;
    std::vector<io::Assignment> keys;
    for (int i = 1; i < argc; ++i) {
      const std::string argument = argv[i];
      if (argument.rfind("--repeats=", 0) == 0) {
        repeats = std::stoi(argument.substr(10));
      } else if (argument.rfind("--", 0) == 0 && argument.find('=') != std::string::npos) {
        const std::size_t equals = argument.find('=');
        keys.push_back({argument.substr(2, equals - 2), argument.substr(equals + 1), "command line"});
      } else if (file.empty()) {
        file = argument;
      } else {
        throw std::invalid_argument("step_kernels: " + argument +
                                    ": expected FILE.ini, --repeats=N or --section.key=value");
      }
    }
    const model::Config config = io::parse_config(bench::read_input_source(file, "step_kernels"), keys);
    const model::Track track(config);
    model::SolverParams params = config.solver;
    params.memory_budget = 0;  // in core
    const std::unique_ptr<solver::LinearSolver> linear = solver::make_linear_solver(params);
    const solver::Newmark newmark(config.time.step, config.time.newmark_beta, config.time.newmark_gamma);
    const auto n = static_cast<std::size_t>(track.dofs().size());
    std::vector<double> start(n);
    for (std::size_t i = 0; i < n; ++i) start[i] = 1e-4 * std::sin(0.37 * static_cast<double>(i));
    solver::TrackStepper stepper(track, *linear, newmark, 0, start);
    stepper.prepare();
    // The solve alone, on a copy of one right-hand side each time (the copy is timed alone too and
    // taken off).
    const solver::RhsMatrix rhs = stepper.rhs();
    const auto [copy_median, copy_best] = time_of(repeats, [&] { stepper.rhs() = rhs; });
    auto [solve_median, solve_best] = time_of(repeats, [&] {
      stepper.rhs() = rhs;
      stepper.solve();
    });
    solve_median -= copy_median;
    solve_best -= copy_best;
    // Whole free-vibration steps (solve, then advance), from the same start.
    stepper.rhs() = rhs;
    bool finite = true;
    const auto [step_median, step_best] = time_of(repeats, [&] {
      stepper.solve();
      finite = stepper.advance(nullptr) && finite;
    });
    const double advance_median = step_median - solve_median, advance_best = step_best - solve_best;
    std::printf(
        "{\"dofs\": %zu, \"solver\": \"%s\", \"repeats\": %d, \"finite\": %s,\n"
        " \"solve_us\": %.4g, \"solve_best_us\": %.4g, \"advance_us\": %.4g, \"advance_best_us\": %.4g,\n"
        " \"solve_and_advance_us\": %.4g, \"solve_and_advance_best_us\": %.4g}\n",
        n, linear->statistics().name.c_str(), repeats, finite ? "true" : "false", solve_median, solve_best,
        advance_median, advance_best, step_median, step_best);
    return finite ? 0 : 1;
  } catch (const std::exception& error) {
    std::cerr << error.what() << "\n";
    return 2;
  }
}
