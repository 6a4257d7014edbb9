// machine_floor: what this machine can do at best, as a floor for a time step's cost.
//
// Measures, on one core, with plain C++ compiled like the rest of dati (CMake Release flags, no
// -march, so SSE2 is the widest vector; the kernels vectorize at -O2 and at -O3):
//  - read bandwidth: the sum of a double array (16 independent accumulators, so the loop is not
//    bound by the add latency) for working sets from 32 KiB (L1) to 512 MiB (DRAM), in GB/s of array read;
//  - read+write bandwidth: a[i] = a[i]*s + b[i] on two arrays of half the working set each, counting
//    24 bytes per element (read a, read b, write a; a's line is already in cache when it is written,
//    so there is no extra write-allocate traffic);
//  - arithmetic: the latency of a dependent multiply-add chain (ns per multiply-add; at the default
//    x86-64 target there is no FMA instruction, so it is a mulsd followed by an addsd), the
//    throughput of independent scalar multiply-adds (vectorization disabled for that loop) and of the
//    same loop auto-vectorized to SSE2 (2 doubles per instruction), in GFlop/s counting 2 flops per
//    multiply-add; and a gather-indexed dot product y += l[t] * x[idx[t]] (idx a permutation within an
//    L1-resident x) with one accumulator, as in a sparse substitution row, and with four.
// Each figure is timed with std::chrono::steady_clock over --repeats repetitions (default 7), each
// of at least 20 ms (the pass count is doubled until that many passes take 20 ms); the table gives
// the best repetition and the median. The kernels are not inlined nor analysed across calls (noipa)
// and their results feed a volatile sink and a printed checksum, so no pass can be dropped or
// hoisted. The clock printed is /proc/cpuinfo's "cpu MHz" (under a hypervisor, the nominal TSC
// rate; the core may run faster). Run it pinned to one core (bench/machine_floor.sh does) on an idle
// machine: another process on that core lowers the medians first, then the bests.
//
// usage: machine_floor [--json] [--repeats=N]
//   --json  print one JSON object instead of the markdown table
#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <numeric>
#include <random>
#include <string>
#include <vector>

namespace {

volatile double g_sink = 0.0;  // every kernel result ends here

constexpr double kMinSampleSeconds = 0.020;

struct Figure {
  std::string name;
  std::size_t working_set = 0;  // bytes; 0 for the arithmetic figures
  std::string unit;
  double best = 0.0;
  double median = 0.0;
};

double seconds_of(const std::function<double(std::size_t)>& run, std::size_t passes) {
  const auto start = std::chrono::steady_clock::now();
  g_sink = g_sink + run(passes);
  const auto stop = std::chrono::steady_clock::now();
  return std::chrono::duration<double>(stop - start).count();
}

// Times run(passes) (which returns a checksum) and converts seconds per pass to the figure's unit
// with to_unit(seconds_per_pass). higher_is_better picks whether best is the largest or smallest.
Figure measure(std::string name, std::size_t working_set, std::string unit, int repeats,
               const std::function<double(std::size_t)>& run, const std::function<double(double)>& to_unit,
               bool higher_is_better = true) {
  std::size_t passes = 1;
  while (seconds_of(run, passes) < kMinSampleSeconds) passes *= 2;
  std::vector<double> values;
  for (int r = 0; r < repeats; ++r)
    values.push_back(to_unit(seconds_of(run, passes) / static_cast<double>(passes)));
  std::sort(values.begin(), values.end());
  const double median = values.size() % 2 == 1
                            ? values[values.size() / 2]
                            : 0.5 * (values[values.size() / 2 - 1] + values[values.size() / 2]);
  return {std::move(name), working_set, std::move(unit), higher_is_better ? values.back() : values.front(),
          median};
}

// ---- bandwidth kernels: blocks with a fixed inner trip count, which GCC vectorizes at -O2 ----

// 16 accumulators (8 SSE2 registers once vectorized): the unroll pragma lets them live in registers.
constexpr std::size_t kReadAccumulators = 16;
[[gnu::noipa]] double read_sum(const double* a, std::size_t n) {
  double acc[kReadAccumulators] = {};
  for (std::size_t i = 0; i < n; i += kReadAccumulators)
#pragma GCC unroll 16
    for (std::size_t j = 0; j < kReadAccumulators; ++j) acc[j] += a[i + j];
  return std::accumulate(acc, acc + kReadAccumulators, 0.0);
}

[[gnu::noipa]] void triad(double* __restrict a, const double* __restrict b, double s, std::size_t n) {
  for (std::size_t i = 0; i < n; i += 8)
    for (std::size_t j = 0; j < 8; ++j) a[i + j] = a[i + j] * s + b[i + j];
}

// ---- arithmetic kernels ----
// x <- x*a + b with a = 0.5, b = 1 converges to 2: no overflow, no subnormals.

[[gnu::noipa]] double dependent_chain(std::size_t passes, double a, double b) {
  double x = 1.0;
  for (std::size_t p = 0; p < passes; ++p) {
    x = x * a + b;  // 8 dependent multiply-adds per pass
    x = x * a + b;
    x = x * a + b;
    x = x * a + b;
    x = x * a + b;
    x = x * a + b;
    x = x * a + b;
    x = x * a + b;
  }
  return x;
}
constexpr std::size_t kChainMadds = 8;

// Independent chains x[j] <- x[j]*a + b, one multiply-add per chain per pass. The unroll pragma lets
// the array live in registers, and consecutive instructions are independent: 12 chains (12 xmm
// registers, 6 cycles of mul+add latency at 2 per cycle) fill the pipelines without spilling.
constexpr std::size_t kScalarLanes = 12;  // 12 scalar registers
constexpr std::size_t kVectorLanes = 24;  // 12 SSE2 registers of 2 doubles

// The AVX2 form of the loop: 4 doubles per instruction, 12 ymm registers; no FMA (the multiply and
// the add stay two instructions, as in the project's kernels); measured when the CPU has AVX2.
constexpr std::size_t kWideLanes = 48;

/// `lanes` chains x[j] <- x[j]*a + b, `passes` times (the unroll pragma keeps them in registers).
template <std::size_t kLanes>
[[gnu::always_inline]] inline double lanes_loop(std::size_t passes, double a, double b) {
  double x[kLanes];
  for (std::size_t j = 0; j < kLanes; ++j) x[j] = static_cast<double>(j);
  for (std::size_t p = 0; p < passes; ++p)
#pragma GCC unroll 48
    for (std::size_t j = 0; j < kLanes; ++j) x[j] = x[j] * a + b;
  return std::accumulate(x, x + kLanes, 0.0);
}

[[gnu::noipa, gnu::optimize("no-tree-loop-vectorize", "no-tree-slp-vectorize")]] double scalar_lanes(
    std::size_t passes, double a, double b) {
  return lanes_loop<kScalarLanes>(passes, a, b);
}

[[gnu::noipa]] double vector_lanes(std::size_t passes, double a, double b) {  // auto-vectorized
  return lanes_loop<kVectorLanes>(passes, a, b);
}

[[gnu::noipa, gnu::target("avx2")]] double wide_vector_lanes(std::size_t passes, double a, double b) {
  return lanes_loop<kWideLanes>(passes, a, b);
}

struct Gather {
  std::vector<double> x, l;
  std::vector<std::uint32_t> idx;
};

// x of 512 doubles (4 KiB); idx = 4 independent random permutations of 0..511 one after the other.
Gather make_gather() {
  constexpr std::size_t n = 512, permutations = 4;
  Gather g;
  g.x.resize(n);
  for (std::size_t i = 0; i < n; ++i) g.x[i] = 1.0 + 1e-3 * static_cast<double>(i);
  std::mt19937 rng(12345);
  std::vector<std::uint32_t> perm(n);
  std::iota(perm.begin(), perm.end(), 0u);
  for (std::size_t k = 0; k < permutations; ++k) {
    std::shuffle(perm.begin(), perm.end(), rng);
    g.idx.insert(g.idx.end(), perm.begin(), perm.end());
  }
  g.l.resize(g.idx.size());
  for (std::size_t t = 0; t < g.l.size(); ++t) g.l[t] = 1e-6 * static_cast<double>(t % 7);
  return g;
}

[[gnu::noipa]] double gather_one(const Gather& g) {
  double y = 0.0;
  for (std::size_t t = 0; t < g.idx.size(); ++t) y += g.l[t] * g.x[g.idx[t]];
  return y;
}

[[gnu::noipa]] double gather_four(const Gather& g) {  // four scalars, so that they stay in registers
  double y0 = 0.0, y1 = 0.0, y2 = 0.0, y3 = 0.0;
  for (std::size_t t = 0; t < g.idx.size(); t += 4) {
    y0 += g.l[t] * g.x[g.idx[t]];
    y1 += g.l[t + 1] * g.x[g.idx[t + 1]];
    y2 += g.l[t + 2] * g.x[g.idx[t + 2]];
    y3 += g.l[t + 3] * g.x[g.idx[t + 3]];
  }
  return (y0 + y1) + (y2 + y3);
}

// ---- machine description ----

std::string read_line(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  return line;
}

std::string cpuinfo_field(const std::string& key) {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);)
    if (line.rfind(key, 0) == 0) {
      const auto colon = line.find(':');
      return colon == std::string::npos ? "" : line.substr(line.find_first_not_of(' ', colon + 1));
    }
  return "";
}

struct Cache {
  std::string level, type, size;
};

std::vector<Cache> caches() {
  std::vector<Cache> out;
  for (int i = 0;; ++i) {
    const std::string dir = "/sys/devices/system/cpu/cpu0/cache/index" + std::to_string(i) + "/";
    const std::string size = read_line(dir + "size");
    if (size.empty()) break;
    out.push_back({read_line(dir + "level"), read_line(dir + "type"), size});
  }
  return out;
}

std::string clock_description() {
  const std::string max_khz = read_line("/sys/devices/system/cpu/cpu0/cpufreq/cpuinfo_max_freq");
  std::string out = "cpuinfo " + cpuinfo_field("cpu MHz") + " MHz";
  if (!max_khz.empty()) out += ", cpufreq max " + std::to_string(std::stol(max_khz) / 1000) + " MHz";
  return out;
}

std::string size_label(std::size_t bytes) {
  if (bytes == 0) return "-";
  return bytes >= (1u << 20) ? std::to_string(bytes >> 20) + " MiB" : std::to_string(bytes >> 10) + " KiB";
}

std::string json_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  bool json = false;
  int repeats = 7;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--json") {
      json = true;
    } else if (arg.rfind("--repeats=", 0) == 0 && std::atoi(arg.c_str() + 10) > 0) {
      repeats = std::atoi(arg.c_str() + 10);
    } else {
      std::fprintf(stderr, "machine_floor: unknown option '%s' (allowed: --json, --repeats=N, N >= 1)\n",
                   arg.c_str());
      return 1;
    }
  }

  const std::vector<std::size_t> sizes = {32u << 10, 256u << 10, 1u << 20, 4u << 20, 64u << 20, 512u << 20};
  // b starts 2112 bytes past a's end: a multiple of 16 and 64 but not of 4096, so that a[i] and b[i]
  // never share their low 12 address bits (4K aliasing would stall the loads behind the stores).
  constexpr std::size_t kTriadGap = 264;
  std::vector<double> buffer(sizes.back() / sizeof(double) + kTriadGap);  // touched outside timing
  for (std::size_t i = 0; i < buffer.size(); ++i) buffer[i] = 1.0 + 1e-9 * static_cast<double>(i % 1000);

  std::vector<Figure> figures;
  for (std::size_t bytes : sizes) {
    const std::size_t n = bytes / sizeof(double);
    const auto run = [&](std::size_t passes) {
      double s = 0.0;
      for (std::size_t p = 0; p < passes; ++p) s += read_sum(buffer.data(), n);
      return s;
    };
    figures.push_back(measure("read (sum)", bytes, "GB/s", repeats, run,
                              [&](double t) { return static_cast<double>(bytes) / t * 1e-9; }));
  }
  for (std::size_t bytes : sizes) {
    const std::size_t half = bytes / sizeof(double) / 2;  // a and b, each half the working set
    double* a = buffer.data();
    const double* b = buffer.data() + half + kTriadGap;
    const auto run = [&](std::size_t passes) {
      for (std::size_t p = 0; p < passes; ++p) triad(a, b, 0.5, half);
      return a[half / 3];
    };
    figures.push_back(measure("read+write (a=a*s+b)", bytes, "GB/s", repeats, run,
                              [&](double t) { return 24.0 * static_cast<double>(half) / t * 1e-9; }));
  }

  const double a = 0.5, b = 1.0;
  figures.push_back(measure(
      "dependent multiply-add latency", 0, "ns/op", repeats,
      [&](std::size_t passes) { return dependent_chain(passes, a, b); },
      [](double t) { return t / kChainMadds * 1e9; }, false));
  const auto gflops = [](double flops_per_pass) {
    return [flops_per_pass](double t) { return flops_per_pass / t * 1e-9; };
  };
  figures.push_back(measure(
      "scalar multiply-add throughput", 0, "GFlop/s", repeats,
      [&](std::size_t passes) { return scalar_lanes(passes, a, b); }, gflops(2.0 * kScalarLanes)));
  figures.push_back(measure(
      "SSE2 vector multiply-add throughput", 0, "GFlop/s", repeats,
      [&](std::size_t passes) { return vector_lanes(passes, a, b); }, gflops(2.0 * kVectorLanes)));
  if (__builtin_cpu_supports("avx2")) {
    figures.push_back(measure(
        "AVX2 vector multiply-add throughput", 0, "GFlop/s", repeats,
        [&](std::size_t passes) { return wide_vector_lanes(passes, a, b); }, gflops(2.0 * kWideLanes)));
  }

  const Gather g = make_gather();
  const auto gather_run = [&](double (*kernel)(const Gather&)) {
    return [&g, kernel](std::size_t passes) {
      double s = 0.0;
      for (std::size_t p = 0; p < passes; ++p) s += kernel(g);
      return s;
    };
  };
  const double gather_flops = 2.0 * static_cast<double>(g.idx.size());
  figures.push_back(measure("gather y += l[t]*x[idx[t]], 1 accumulator", 0, "GFlop/s", repeats,
                            gather_run(gather_one), gflops(gather_flops)));
  figures.push_back(measure("gather y += l[t]*x[idx[t]], 4 accumulators", 0, "GFlop/s", repeats,
                            gather_run(gather_four), gflops(gather_flops)));

  const std::string cpu = cpuinfo_field("model name");
  const std::string clock = clock_description();
  const std::vector<Cache> cache_list = caches();
  const double checksum = g_sink;
  if (json) {
    std::printf("{\"cpu\": \"%s\", \"clock\": \"%s\", \"repeats\": %d, \"caches\": [",
                json_escape(cpu).c_str(), json_escape(clock).c_str(), repeats);
    for (std::size_t i = 0; i < cache_list.size(); ++i)
      std::printf("%s{\"level\": %s, \"type\": \"%s\", \"size\": \"%s\"}", i ? ", " : "",
                  cache_list[i].level.c_str(), cache_list[i].type.c_str(), cache_list[i].size.c_str());
    std::printf("], \"figures\": [");
    for (std::size_t i = 0; i < figures.size(); ++i)
      std::printf(
          "%s{\"name\": \"%s\", \"working_set_bytes\": %zu, \"unit\": \"%s\", \"best\": %.4g, "
          "\"median\": %.4g}",
          i ? ", " : "", json_escape(figures[i].name).c_str(), figures[i].working_set,
          figures[i].unit.c_str(), figures[i].best, figures[i].median);
    std::printf("], \"checksum\": %.17g}\n", checksum);
    return 0;
  }
  std::printf("CPU: %s; clock: %s\nCaches (cpu0):", cpu.c_str(), clock.c_str());
  for (const Cache& c : cache_list)
    std::printf(" L%s %s %s;", c.level.c_str(), c.type.c_str(), c.size.c_str());
  std::printf("\nBest and median of %d repetitions of >= 20 ms each.\n\n", repeats);
  std::printf("| measure | working set | unit | best | median |\n|---|---|---|---|---|\n");
  for (const Figure& f : figures)
    std::printf("| %s | %s | %s | %.3g | %.3g |\n", f.name.c_str(), size_label(f.working_set).c_str(),
                f.unit.c_str(), f.best, f.median);
  std::printf("\nchecksum %.17g\n", checksum);
  return 0;
}
