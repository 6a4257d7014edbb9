// step_floor: what one time step of a run must touch and compute, counted from the run's own
// structures, and the fastest the step can be on a machine of given bandwidth and throughput
// (docs/performance.md, "The time step at the machine's limit").
//
//   step_floor [FILE.ini] [--window=DOFS] [--bandwidth-gbs=B] [--gflops=F] [--latency-ns=L]
//              [--reach=DOFS] [--section.key=value ...]
//
// FILE.ini (default: the embedded default input) and the overrides give the track; --window is the
// mean active window of the run in DOFs (the result file's /run window_mean_dofs; default: every DOF).
// Prints one JSON object. What a step on a window of W DOFs must do, as fractions W/n of the whole
// track's counts:
//   - the substitution (docs/solvers.md): forward L y = b with z = D^-1 y and backward L^T x = z over
//     the factor of K + a1 C + a0 M: 2 flops (a multiply and a subtraction) per entry of L and pass,
//     1 per pivot; it reads the factor's bytes twice (once per pass) and reads and writes b twice;
//   - the advance pass (solver/dynamic_system.hpp): the Newmark update and the next predictors
//     (20 flops per DOF: 10 multiplications, 10 additions), M p_m + C p_c of the next right-hand side
//     (2 flops per matrix, entry and use: the diagonal once, every off-diagonal entry twice, for its
//     row and its column), u, v and a read and written, the solution read and the next right-hand
//     side written.
// M and C are stored once per distinct row (a few KiB): their values are not counted as traffic.
// With --reach (the run's measured reach of K^-1 in DOFs, the JSON summary's window.reach_dofs),
// also the rest a windowed step must touch and compute, for its w wheels:
//   - the wheels' loads: each wheel's load is its unit responses at the rail nodes it acts on (at
//     least the two of its element), four cached columns a node over the node's response window of
//     2 (reach + b) + 1 rows (b: the half-bandwidth of M and C, which the cached M e_w and C e_w
//     spread over): the four columns read and the solution's rows read and written, 8 flops a row;
//   - the compliance: per pair of wheels the patch mean (4 terms) of those responses, 64 flops;
//   - the envelopes: the max and min of every rail node's deflection and every sleeper's and
//     ballast's displacement in the window, read (16 B an entry; the value itself is the update's).
// The contact Newton (some 10 n^2 flops an iteration for n wheels) and the step's output row (a few
// hundred bytes) are below 1 % of the rest at these rates and are not counted.
// With --bandwidth-gbs (the bandwidth of the cache level the step's working set fits) and --gflops
// (the SIMD multiply-add throughput), the throughput floor is max(bytes / bandwidth, flops /
// throughput). With --latency-ns too (a dependent multiply-add's latency): the substitution is a
// recurrence (each pivot's value waits for the update by the one before it: one dependent
// multiply-add per pivot and pass), so its floor is max(2 W latency, its bytes / bandwidth, its
// flops / throughput); the advance pass has no recurrence (its rows are independent): max(its bytes
// / bandwidth, its flops / throughput); the step's floor is their sum.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "bench/input_source.hpp"
#include "io/config.hpp"
#include "model/track.hpp"
#include "scratch/record_store.hpp"
#include "solver/linear/frontal/front_plan.hpp"
#include "solver/linear/frontal/last_appearance.hpp"
#include "solver/sparse_ops.hpp"
#include "solver/track_matrix.hpp"

namespace {

using namespace dati;

struct Options {
  std::string file;
  double window = 0.0;
  double bandwidth_gbs = 0.0;
  double gflops = 0.0;
  double latency_ns = 0.0;
  double reach = -1.0;
  std::vector<io::Assignment> keys;
};

Options parse(int argc, char** argv) {
  Options options;
  for (int i = 1; i < argc; ++i) {
    const std::string argument = argv[i];
    const auto value_of = [&](const std::string& prefix) {
      return std::stod(argument.substr(prefix.size()));
    };
    if (argument.rfind("--window=", 0) == 0) {
      options.window = value_of("--window=");
    } else if (argument.rfind("--bandwidth-gbs=", 0) == 0) {
      options.bandwidth_gbs = value_of("--bandwidth-gbs=");
    } else if (argument.rfind("--gflops=", 0) == 0) {
      options.gflops = value_of("--gflops=");
    } else if (argument.rfind("--latency-ns=", 0) == 0) {
      options.latency_ns = value_of("--latency-ns=");
    } else if (argument.rfind("--reach=", 0) == 0) {
      options.reach = value_of("--reach=");
    } else if (argument.rfind("--", 0) == 0 && argument.find('=') != std::string::npos) {
      const std::size_t equals = argument.find('=');
      options.keys.push_back({argument.substr(2, equals - 2), argument.substr(equals + 1), "command line"});
    } else if (options.file.empty() && argument.rfind("--", 0) != 0) {
      options.file = argument;
    } else {
      throw std::invalid_argument("step_floor: " + argument +
                                  ": expected FILE.ini, --window=DOFS, --bandwidth-gbs=B, --gflops=F, "
                                  "--latency-ns=L, --reach=DOFS or --section.key=value");
    }
  }
  return options;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const Options options = parse(argc, argv);
    const model::Config config =
        io::parse_config(bench::read_input_source(options.file, "step_floor"), options.keys);
    const model::Track track(config);
    const auto n = static_cast<double>(track.dofs().size());

    // The factor's entries: the front simulation of the frontal solver's analysis.
    const solver::TrackMatrixStream effective(track, 1.0, 1.0, 1.0);
    solver::frontal::LastAppearances last;
    solver::frontal::find_last_appearances(effective, track.dofs().size(), last);
    scratch::StoreOptions probe;
    probe.memory_budget = 0;
    const std::size_t capacity = scratch::RecordStore(probe).max_record_bytes();
    const solver::frontal::FrontPlan plan = solver::frontal::plan_front(effective, last.bits, capacity);
    const auto pivots = static_cast<double>(plan.records.pivots);
    const auto l_entries = static_cast<double>(plan.records.values - plan.records.pivots);
    const auto factor_bytes = static_cast<double>(plan.records.total_bytes);

    // M and C.
    const solver::MatrixCoefficients mass_and_damping[2] = {{0.0, 0.0, 1.0}, {0.0, 1.0, 0.0}};
    const solver::SymmetricSparse operators = solver::SymmetricSparse::from_track(track, mass_and_damping);
    const auto upper = static_cast<double>(operators.nonzeros());
    const double off_diagonal = upper - n;

    const double window = options.window > 0.0 ? std::min(options.window, n) : n;
    const double share = window / n;
    const double substitution_flops = share * (4.0 * l_entries + pivots);
    const double update_flops = window * 20.0;
    const double product_flops = share * 2.0 * 2.0 * (n + 2.0 * off_diagonal);
    const double flops = substitution_flops + update_flops + product_flops;
    const double factor_traffic = share * 2.0 * factor_bytes;
    const double substitution_vector_traffic = window * 8.0 * 4.0;  // b read and written in both passes
    const double advance_traffic = window * 8.0 * (6.0 + 2.0);      // u, v, a; the solution, the next rhs
    const double vector_traffic = substitution_vector_traffic + advance_traffic;
    const double bytes = factor_traffic + vector_traffic;
    const double working_set = share * factor_bytes + window * 8.0 * 5.0;

    // The rest of a windowed step (--reach): the wheels' loads, the compliance, the envelopes.
    const double wheels = 4.0 * config.vehicle.count;
    const double response_rows =
        std::min(n, 2.0 * (options.reach + static_cast<double>(operators.bandwidth())) + 1.0);
    const double load_nodes = 2.0 * wheels;
    const double response_traffic = load_nodes * response_rows * 8.0 * (4.0 + 2.0);
    const double response_flops = load_nodes * response_rows * 8.0;
    const double compliance_flops = 64.0 * wheels * wheels;
    const auto& dofs = track.dofs();
    const double envelope_entries = share * static_cast<double>(dofs.rail_nodes() + 2 * dofs.sleepers());
    const double envelope_traffic = envelope_entries * 16.0;
    const double rest_traffic = response_traffic + envelope_traffic;
    const double rest_flops = response_flops + compliance_flops;

    std::printf("{\"dofs\": %.0f, \"window_dofs\": %.0f, \"half_bandwidth\": %lld, \"max_front\": %zu,\n", n,
                window, static_cast<long long>(operators.bandwidth()), plan.max_front);
    std::printf(" \"factor_bytes\": %.0f, \"factor_pivots\": %.0f, \"factor_l_entries\": %.0f,\n",
                factor_bytes, pivots, l_entries);
    std::printf(" \"mass_damping_upper_entries\": %.0f, \"mass_damping_entries_per_row\": %.3f,\n", upper,
                (n + 2.0 * off_diagonal) / n);
    std::printf(
        " \"bytes_per_step\": %.0f, \"factor_bytes_per_step\": %.0f, \"vector_bytes_per_step\": %.0f,\n",
        bytes, factor_traffic, vector_traffic);
    std::printf(" \"working_set_bytes\": %.0f,\n", working_set);
    std::printf(
        " \"flops_per_step\": %.0f, \"substitution_flops\": %.0f, \"update_flops\": %.0f, "
        "\"product_flops\": %.0f",
        flops, substitution_flops, update_flops, product_flops);
    if (options.bandwidth_gbs > 0.0 && options.gflops > 0.0) {
      const double memory_us = bytes / (options.bandwidth_gbs * 1e3);
      const double compute_us = flops / (options.gflops * 1e3);
      std::printf(
          ",\n \"bandwidth_gbs\": %.4g, \"gflops\": %.4g, \"memory_floor_us\": %.4g, "
          "\"compute_floor_us\": %.4g, \"floor_us\": %.4g",
          options.bandwidth_gbs, options.gflops, memory_us, compute_us, std::max(memory_us, compute_us));
      if (options.latency_ns > 0.0) {
        const double per_byte_us = 1.0 / (options.bandwidth_gbs * 1e3);
        const double per_flop_us = 1.0 / (options.gflops * 1e3);
        const double chain_us = 2.0 * window * options.latency_ns * 1e-3;
        const double substitution_us =
            std::max({chain_us, (factor_traffic + substitution_vector_traffic) * per_byte_us,
                      substitution_flops * per_flop_us});
        const double advance_us =
            std::max(advance_traffic * per_byte_us, (update_flops + product_flops) * per_flop_us);
        std::printf(
            ",\n \"latency_ns\": %.4g, \"substitution_chain_us\": %.4g, \"substitution_floor_us\": %.4g, "
            "\"advance_floor_us\": %.4g, \"step_floor_us\": %.4g",
            options.latency_ns, chain_us, substitution_us, advance_us, substitution_us + advance_us);
        if (options.reach >= 0.0) {
          const double rest_us = std::max(rest_traffic * per_byte_us, rest_flops * per_flop_us);
          std::printf(
              ",\n \"reach_dofs\": %.0f, \"wheels\": %.0f, \"response_rows\": %.0f, "
              "\"response_bytes\": %.0f, \"envelope_bytes\": %.0f, \"rest_flops\": %.0f, "
              "\"rest_floor_us\": %.4g, \"whole_step_floor_us\": %.4g",
              options.reach, wheels, response_rows, response_traffic, envelope_traffic, rest_flops, rest_us,
              substitution_us + advance_us + rest_us);
        }
      }
    }
    std::printf("}\n");
    return 0;
  } catch (const std::exception& error) {
    std::cerr << error.what() << "\n";
    return 2;
  }
}
