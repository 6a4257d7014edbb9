// solver_bench: the linear-solver benchmark (see docs/performance.md, "Linear solvers").
//
//   solver_bench [--sizes=1e4,1e5,1e6,1e7] [--repeats=3] [--scratch-dir=/tmp] [--budget=32M]
//                [--solvers=lapack,frontal,frontal-ooc,frontal-ooc-cold,band,cholmod]
//
// The driver runs every (n, solver, right-hand sides) configuration in its own child process (this
// executable, exec'ed with --child ...), one after the other, and prints to stdout a markdown report:
// the table (rows n x solver) and the target ratios (docs/performance.md) computed from the same run.
// Progress goes to stderr. For each n the LAPACK 5-RHS child runs first and writes the reference solution (n
// x 5 doubles) to the scratch directory; every other child checks its solution against it (relative 1e-10)
// and the file is removed when n is done. Children run with OPENBLAS_NUM_THREADS=1: every solver is
// single-threaded, as is the MUMPS build the targets compare with. Exit status: 0 all configurations ran and
// agree with LAPACK; 2 a solution check failed; 1 a child failed or bad arguments.

#include <sys/statfs.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "bench/bench_child.hpp"
#include "bench/process.hpp"
#include "model/dof_map.hpp"
#include "model/parameters.hpp"

namespace dati::bench {
namespace {

/// Every solver must agree with LAPACK's solution to this relative 2-norm per column
/// (the solvers' contract, docs/solvers.md: they agree to round-off, 1e-10 or better; these matrices are well
/// conditioned, the a0 M term dominates K, so round-off differences are ~1e-16).
constexpr double kAgreement = 1e-10;
constexpr double kMiB = 1024.0 * 1024.0;

// The MUMPS reference figures of the performance targets (MUMPS 5.5 sequential, out of core, band kd = 7, n =
// 1e7).
constexpr double kMumpsOocFactorizeSeconds = 25.0;
constexpr double kMumpsOocSolveSeconds = 19.4;
constexpr double kMumpsOocPeakRssBytes = 3.6e9;  // "3.6 GB", read as 10^9 bytes

struct DriverOptions {
  std::vector<std::int64_t> sizes{10'000, 100'000, 1'000'000, 10'000'000};
  std::vector<std::string> solvers{"lapack", "frontal", "frontal-ooc", "frontal-ooc-cold", "band", "cholmod"};
  int repeats = 3;
  std::string scratch_dir = "/tmp";
  std::uint64_t budget_bytes = std::uint64_t{32} << 20;
};

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::stringstream stream(text);
  std::string part;
  while (std::getline(stream, part, separator)) {
    if (!part.empty()) parts.push_back(part);
  }
  return parts;
}

std::int64_t parse_count(const std::string& key, const std::string& text) {
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || !(value >= 1.0) || value > 1e12) {
    throw std::invalid_argument(key + "=" + text + ": expected a positive count such as 1e6");
  }
  return std::llround(value);
}

std::uint64_t parse_bytes(const std::string& key, const std::string& text) {
  if (text.empty()) throw std::invalid_argument(key + "=: expected bytes such as 32M");
  std::uint64_t scale = 1;
  std::string digits = text;
  switch (text.back()) {
    case 'K':
      scale = std::uint64_t{1} << 10;
      break;
    case 'M':
      scale = std::uint64_t{1} << 20;
      break;
    case 'G':
      scale = std::uint64_t{1} << 30;
      break;
    default:
      break;
  }
  if (scale != 1) digits.pop_back();
  return static_cast<std::uint64_t>(parse_count(key, digits)) * scale;
}

/// Repetitions for a size: `repeats`, but at least 10 for n <= 1e5, where one call takes
/// milliseconds and the machine's noise (2 shared cores) would otherwise dominate the best time.
int repeats_for(std::int64_t dofs, int repeats) {
  return dofs <= 100'000 ? std::max(repeats, 10) : repeats;
}

/// track.sleepers giving the DOF count closest to `dofs` with the default element layout.
std::int64_t sleepers_for(std::int64_t dofs) {
  const model::TrackParams track;
  const model::DofMap two(2, track.elements_per_bay);
  const model::DofMap three(3, track.elements_per_bay);
  const std::int64_t stride = three.size() - two.size();
  return std::max<std::int64_t>(
      3, 2 + std::llround(static_cast<double>(dofs - two.size()) / static_cast<double>(stride)));
}

std::string format(const char* pattern, double value) {
  if (!std::isfinite(value)) return "–";
  char text[64];
  std::snprintf(text, sizeof text, pattern, value);
  return text;
}

std::string seconds_text(double value) {
  if (!std::isfinite(value)) return "–";
  if (value >= 100.0) return format("%.1f", value);
  if (value >= 1.0) return format("%.3f", value);
  return format("%.3g", value);
}

std::string dofs_text(std::int64_t n) {
  const std::string digits = std::to_string(n);
  std::string grouped;
  for (std::size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0 && digits[i - 1] != '-') grouped.push_back(',');
    grouped.push_back(digits[i]);
  }
  return grouped;
}

std::string display_name(const std::string& solver) {
  if (solver == "lapack") return "LAPACK dpbtrf/dpbtrs";
  if (solver == "frontal") return "frontal in-core";
  if (solver == "frontal-ooc") return "frontal out-of-core (page cache warm)";
  if (solver == "frontal-ooc-cold") return "frontal out-of-core (page cache dropped)";
  if (solver == "band") return "variable band";
  if (solver == "cholmod") return "CHOLMOD (natural order)";
  return solver;
}

/// What one child reported: its "key value" lines (repeated keys keep every value in order) and
/// the figures from wait4.
struct ChildRecord {
  ChildResult process;
  std::multimap<std::string, std::string> values;

  bool ok() const { return process.exit_code == 0; }
  double number(const std::string& key) const {
    const auto found = values.find(key);
    if (!ok() || found == values.end()) return std::nan("");
    return std::stod(found->second);
  }
  std::vector<std::string> all(const std::string& key) const {
    std::vector<std::string> list;
    const auto [first, last] = values.equal_range(key);
    for (auto it = first; it != last; ++it) list.push_back(it->second);
    return list;
  }
  double peak_rss_bytes() const {
    return ok() ? 1024.0 * static_cast<double>(process.max_rss_kib) : std::nan("");
  }
};

ChildRecord parse(const ChildResult& result) {
  ChildRecord record;
  record.process = result;
  std::istringstream lines(result.output);
  std::string line;
  while (std::getline(lines, line)) {
    const auto space = line.find(' ');
    if (space == std::string::npos) continue;
    record.values.emplace(line.substr(0, space), line.substr(space + 1));
  }
  return record;
}

struct Key {
  std::int64_t n_target;
  std::string solver;
  int rhs;
  bool operator<(const Key& other) const {
    return std::tie(n_target, solver, rhs) < std::tie(other.n_target, other.solver, other.rhs);
  }
};

class Driver {
 public:
  explicit Driver(DriverOptions options) : options_(std::move(options)), executable_(self_executable()) {}

  int run() {
    ::setenv("OPENBLAS_NUM_THREADS", "1", 1);
    std::filesystem::create_directories(options_.scratch_dir);
    print_header();
    for (const std::int64_t n : options_.sizes) run_size(n);
    print_table();
    print_ratios();
    print_details();
    if (failed_) return 1;
    return check_failed_ ? 2 : 0;
  }

 private:
  void run_size(std::int64_t n) {
    const std::string reference = options_.scratch_dir + "/dati-bench-reference-" +
                                  std::to_string(::getpid()) + "-" + std::to_string(n) + ".bin";
    const bool has_lapack =
        std::find(options_.solvers.begin(), options_.solvers.end(), "lapack") != options_.solvers.end();
    // The LAPACK 5-RHS child first: it writes the reference the others are checked against.
    std::vector<std::pair<std::string, int>> order;
    if (has_lapack) order.emplace_back("lapack", 5);
    for (const std::string& solver : options_.solvers) {
      for (const int rhs : {1, 5}) {
        if (solver == "lapack" && rhs == 5) continue;
        order.emplace_back(solver, rhs);
      }
    }
    for (const auto& [solver, rhs] : order) {
      std::vector<std::string> argv{executable_,
                                    "--child",
                                    "--solver=" + solver,
                                    "--sleepers=" + std::to_string(sleepers_for(n)),
                                    "--rhs=" + std::to_string(rhs),
                                    "--repeats=" + std::to_string(repeats_for(n, options_.repeats)),
                                    "--scratch-dir=" + options_.scratch_dir,
                                    "--budget=" + std::to_string(options_.budget_bytes)};
      if (has_lapack) argv.push_back("--reference=" + reference);
      std::fprintf(stderr, "solver_bench: n ~ %s, %s, %d RHS ... ", dofs_text(n).c_str(), solver.c_str(),
                   rhs);
      const ChildRecord record = parse(run_child(argv));
      std::fprintf(
          stderr, "%s, %.1f s, peak RSS %.0f MiB\n",
          record.ok() ? "ok" : ("FAILED (exit " + std::to_string(record.process.exit_code) + ")").c_str(),
          record.process.wall_seconds, static_cast<double>(record.process.max_rss_kib) / 1024.0);
      if (!record.ok()) failed_ = true;
      const double check = record.number("check");
      if (record.ok() && has_lapack && !(check <= kAgreement)) check_failed_ = true;
      records_[Key{n, solver, rhs}] = record;
    }
    std::filesystem::remove(reference);
  }

  const ChildRecord* find(std::int64_t n, const std::string& solver, int rhs) const {
    const auto found = records_.find(Key{n, solver, rhs});
    return found == records_.end() ? nullptr : &found->second;
  }
  double number(std::int64_t n, const std::string& solver, int rhs, const std::string& key) const {
    const ChildRecord* record = find(n, solver, rhs);
    return record ? record->number(key) : std::nan("");
  }
  double peak_rss(std::int64_t n, const std::string& solver, int rhs) const {
    const ChildRecord* record = find(n, solver, rhs);
    return record ? record->peak_rss_bytes() : std::nan("");
  }
  bool has(const std::string& solver) const {
    return std::find(options_.solvers.begin(), options_.solvers.end(), solver) != options_.solvers.end();
  }
  std::optional<std::int64_t> size_near(std::int64_t target) const {
    for (const std::int64_t n : options_.sizes) {
      if (n == target) return n;
    }
    return std::nullopt;
  }

  void print_header() const {
    struct statfs info {};
    std::string filesystem = "unknown";
    double free_gib = std::nan("");
    if (::statfs(options_.scratch_dir.c_str(), &info) == 0) {
      constexpr long kTmpfsMagic = 0x01021994;
      constexpr long kExt4Magic = 0xEF53;
      char type[32];
      std::snprintf(type, sizeof type, "0x%lx", static_cast<long>(info.f_type));
      filesystem = static_cast<long>(info.f_type) == kTmpfsMagic
                       ? std::string("tmpfs (") + type + ", memory!)"
                   : static_cast<long>(info.f_type) == kExt4Magic ? std::string("ext2/3/4 (") + type + ")"
                                                                  : std::string(type);
      free_gib = static_cast<double>(info.f_bavail) * static_cast<double>(info.f_bsize) / (kMiB * 1024.0);
    }
    std::ifstream load("/proc/loadavg");
    std::string load_average;
    std::getline(load, load_average);
    std::printf("Run of `solver_bench`: sizes");
    for (const std::int64_t n : options_.sizes) std::printf(" %s", dofs_text(n).c_str());
    std::printf(
        "; best of %d repetitions (at least 10 for n <= 100,000); out-of-core budget %.0f MiB; scratch dir "
        "`%s` on %s, %.0f GiB free; "
        "OPENBLAS_NUM_THREADS=1; load average at start: %s.\n\n",
        options_.repeats, static_cast<double>(options_.budget_bytes) / kMiB, options_.scratch_dir.c_str(),
        filesystem.c_str(), free_gib, load_average.c_str());
  }

  void print_table() const {
    std::printf(
        "| n | solver | front / kd | analyze s | factorize s | solve-1 s | solve-5 s | peak RSS 1-RHS MiB | "
        "peak RSS 5-RHS MiB | factor MiB | scratch read MiB per solve | check vs LAPACK |\n");
    std::printf("|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n");
    for (const std::int64_t target : options_.sizes) {
      for (const std::string& solver : options_.solvers) {
        const ChildRecord* one = find(target, solver, 1);
        const ChildRecord* five = find(target, solver, 5);
        const ChildRecord* any = one && one->ok() ? one : five;
        if (any == nullptr) continue;
        std::string n_text =
            any->ok() ? dofs_text(static_cast<std::int64_t>(any->number("n"))) : dofs_text(target);
        double check =
            std::fmax(one ? one->number("check") : std::nan(""), five ? five->number("check") : std::nan(""));
        std::string check_text;
        if (solver == "lapack") {
          check_text = "reference; residual " +
                       format("%.1e", std::fmax(one ? one->number("residual") : std::nan(""),
                                                five ? five->number("residual") : std::nan("")));
        } else if (!has("lapack")) {
          check_text = "no reference";
        } else {
          check_text = format("%.1e", check) + (check <= kAgreement ? " ok" : " FAIL");
        }
        if ((one && !one->ok()) || (five && !five->ok())) check_text += " (a child failed)";
        std::printf(
            "| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n", n_text.c_str(),
            display_name(solver).c_str(), format("%.0f", any->number("front")).c_str(),
            seconds_text(any->number("analyze_s")).c_str(),
            seconds_text(factorize_time(target, solver).wall).c_str(),
            seconds_text(number(target, solver, 1, "solve_s")).c_str(),
            seconds_text(number(target, solver, 5, "solve_s")).c_str(),
            format("%.0f", peak_rss(target, solver, 1) / kMiB).c_str(),
            format("%.0f", peak_rss(target, solver, 5) / kMiB).c_str(),
            format("%.1f", any->number("factor_bytes") / kMiB).c_str(),
            solver == "lapack"
                ? "–"
                : format("%.1f", number(target, solver, 1, "scratch_read_per_solve_bytes") / kMiB).c_str(),
            check_text.c_str());
      }
    }
    std::printf(
        "\nfactorize s: best of the 1-RHS and 5-RHS children, each the best of %d (at least 10 for n <= "
        "100,000); for LAPACK dpbtrf only "
        "(assembling the band from the stream is reported below). solve-k s: one solve call with k "
        "right-hand sides. peak RSS: wait4() ru_maxrss of the child, which holds the solver, the track "
        "model and 8 n k bytes of right-hand sides. scratch read: bytes read from the scratch file "
        "during one 1-RHS solve.\n\n",
        options_.repeats);
  }

  /// A time of one configuration: the best wall time and the CPU time (all threads) of that run.
  struct Timing {
    double wall = std::nan("");
    double cpu = std::nan("");
  };
  Timing solve_time(std::int64_t n, const std::string& solver, int rhs) const {
    return {number(n, solver, rhs, "solve_s"), number(n, solver, rhs, "solve_cpu_s")};
  }
  /// The factorize time of whichever of the two children had the best wall time.
  Timing factorize_time(std::int64_t n, const std::string& solver) const {
    const double one = number(n, solver, 1, "factorize_s");
    const double five = number(n, solver, 5, "factorize_s");
    const int rhs = std::isnan(five) || one <= five ? 1 : 5;
    return {number(n, solver, rhs, "factorize_s"), number(n, solver, rhs, "factorize_cpu_s")};
  }
  static Timing ratio(const Timing& a, const Timing& b) { return {a.wall / b.wall, a.cpu / b.cpu}; }

  /// A ratio target: met is judged on the wall-time ratio; the CPU-time ratio is shown next to it.
  void time_row(const std::string& what, std::int64_t n, const Timing& measured, const std::string& target,
                bool (*met)(double)) const {
    std::printf("| %s | %s | %s | %s | %s | %s |\n", what.c_str(), dofs_text(n).c_str(),
                format("%.3g", measured.wall).c_str(), format("%.3g", measured.cpu).c_str(), target.c_str(),
                !std::isfinite(measured.wall) ? "–"
                : met == nullptr              ? ""
                : met(measured.wall)          ? "yes"
                                              : "**no**");
  }
  void plain_row(const std::string& what, std::int64_t n, double measured, const std::string& target,
                 bool (*met)(double)) const {
    std::printf("| %s | %s | %s | – | %s | %s |\n", what.c_str(), dofs_text(n).c_str(),
                format("%.3g", measured).c_str(), target.c_str(),
                !std::isfinite(measured) ? "–"
                : met == nullptr         ? ""
                : met(measured)          ? "yes"
                                         : "**no**");
  }

  void print_ratios() const {
    std::printf(
        "| target | n | measured (wall) | same with CPU times | required | met |\n"
        "|---|---:|---:|---:|---|---|\n");
    for (const std::int64_t n : options_.sizes) {
      if (has("frontal") && has("lapack")) {
        time_row("frontal in-core solve-5 / dpbtrs (nrhs 5)", n,
                 ratio(solve_time(n, "frontal", 5), solve_time(n, "lapack", 5)), "≤ 0.5",
                 [](double r) { return r <= 0.5; });
        time_row("frontal in-core solve-1 / dpbtrs (nrhs 1)", n,
                 ratio(solve_time(n, "frontal", 1), solve_time(n, "lapack", 1)), "≤ 1.2",
                 [](double r) { return r <= 1.2; });
        time_row("frontal in-core factorize / dpbtrf", n,
                 ratio(factorize_time(n, "frontal"), factorize_time(n, "lapack")), "≤ 1.5",
                 [](double r) { return r <= 1.5; });
        // Context, no target: the frontal factorize assembles from the stream as it goes; LAPACK's
        // band has to be assembled before dpbtrf.
        const double assemble =
            std::fmin(number(n, "lapack", 1, "assemble_s"), number(n, "lapack", 5, "assemble_s"));
        plain_row("frontal in-core factorize / (band assembly + dpbtrf), context", n,
                  factorize_time(n, "frontal").wall / (factorize_time(n, "lapack").wall + assemble), "–",
                  nullptr);
        // Context: a dati run factorizes once, on fresh memory; this is the first of the repetitions
        // (1-RHS children), LAPACK's including its first band assembly (which first touches the band).
        plain_row(
            "first factorize: frontal in-core / (first band assembly + first dpbtrf), context", n,
            number(n, "frontal", 1, "factorize_first_s") /
                (number(n, "lapack", 1, "assemble_first_s") + number(n, "lapack", 1, "factorize_first_s")),
            "–", nullptr);
      }
      if (has("frontal") && has("cholmod")) {
        time_row("frontal in-core factorize / CHOLMOD factorize", n,
                 ratio(factorize_time(n, "frontal"), factorize_time(n, "cholmod")), "< 1",
                 [](double r) { return r < 1.0; });
        for (const int rhs : {1, 5}) {
          time_row("frontal in-core solve-" + std::to_string(rhs) + " / CHOLMOD solve-" + std::to_string(rhs),
                   n, ratio(solve_time(n, "frontal", rhs), solve_time(n, "cholmod", rhs)), "< 1",
                   [](double r) { return r < 1.0; });
        }
      }
    }
    if (const auto n = size_near(1'000'000); n && has("frontal")) {
      for (const std::string ooc : {"frontal-ooc", "frontal-ooc-cold"}) {
        if (!has(ooc)) continue;
        for (const int rhs : {1, 5}) {
          time_row(
              display_name(ooc) + " solve-" + std::to_string(rhs) + " / in-core solve-" + std::to_string(rhs),
              *n, ratio(solve_time(*n, ooc, rhs), solve_time(*n, "frontal", rhs)), "≤ 1.5",
              [](double r) { return r <= 1.5; });
        }
      }
    }
    if (const auto n = size_near(10'000'000); n) {
      for (const std::string ooc : {"frontal-ooc", "frontal-ooc-cold"}) {
        if (!has(ooc)) continue;
        for (const int rhs : {1, 5}) {
          const double rss = peak_rss(*n, ooc, rhs);
          const double rhs_bytes = number(*n, ooc, rhs, "rhs_bytes");
          const double allowed = static_cast<double>(options_.budget_bytes) + rhs_bytes + 32.0 * kMiB;
          plain_row(display_name(ooc) + " peak RSS (" + std::to_string(rhs) + " RHS) / (budget + RHS " +
                        format("%.0f", rhs_bytes / kMiB) + " MiB + 32 MiB)",
                    *n, rss / allowed, "≤ 1", [](double r) { return r <= 1.0; });
          if (has("frontal")) {
            const double in_core = peak_rss(*n, "frontal", rhs);
            plain_row(display_name(ooc) + " peak RSS / in-core peak RSS (" + std::to_string(rhs) + " RHS)",
                      *n, rss / in_core, "< 0.25", [](double r) { return r < 0.25; });
            plain_row("same, the " + format("%.0f", rhs_bytes / kMiB) + " MiB of RHS taken off both, context",
                      *n, (rss - rhs_bytes) / (in_core - rhs_bytes), "–", nullptr);
          }
        }
        time_row("MUMPS OOC solve 19.4 s / " + display_name(ooc) + " solve-1", *n,
                 {kMumpsOocSolveSeconds / number(*n, ooc, 1, "solve_s"), std::nan("")}, "≥ 10",
                 [](double r) { return r >= 10.0; });
        plain_row("MUMPS OOC peak RSS 3.6 GB / " + display_name(ooc) + " peak RSS (1 RHS)", *n,
                  kMumpsOocPeakRssBytes / peak_rss(*n, ooc, 1), "≥ 10", [](double r) { return r >= 10.0; });
        time_row("MUMPS OOC factorize 25 s / " + display_name(ooc) + " factorize, context", *n,
                 {kMumpsOocFactorizeSeconds / factorize_time(*n, ooc).wall, std::nan("")}, "–", nullptr);
      }
    }
    std::printf(
        "\nmet is judged on wall times (best of the repetitions). The CPU-time ratio (all threads, user + "
        "system, of the same runs) is shown because the machine is shared: a wall time above the CPU "
        "time means the process waited, for the disk or for a core.\n\n");
  }

  void print_details() const {
    std::printf("<details><summary>Every child process</summary>\n\n");
    std::printf(
        "| n | solver | RHS | exit | wall s | user s | sys s | ru_maxrss MiB | VmHWM MiB | RSS before solver "
        "MiB "
        "| factorize runs s | solve runs s | other |\n");
    std::printf("|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---|---|---|\n");
    for (const auto& [key, record] : records_) {
      auto join = [&](const std::string& name) {
        std::string text;
        for (const std::string& value : record.all(name))
          text += (text.empty() ? "" : ", ") + seconds_text(std::stod(value));
        return text;
      };
      std::string other;
      for (const char* name : {"load_at_start", "factorize_first_s", "assemble_first_s", "factorize_cpu_s",
                               "factorize_sys_s", "solve_cpu_s", "solve_sys_s", "assemble_s", "residual",
                               "cached_after_factorize", "predicted_factor_bytes", "scratch_written_bytes"}) {
        const auto found = record.values.find(name);
        if (found != record.values.end())
          other += std::string(other.empty() ? "" : "; ") + name + " " + found->second;
      }
      const auto cached = record.all("cached_before_solve");
      if (!cached.empty()) {
        other += std::string(other.empty() ? "" : "; ") + "cached_before_solve";
        for (const std::string& value : cached) other += " " + value;
      }
      std::printf("| %s | %s | %d | %d | %.1f | %.1f | %.1f | %.0f | %s | %s | %s | %s | %s |\n",
                  dofs_text(key.n_target).c_str(), key.solver.c_str(), key.rhs, record.process.exit_code,
                  record.process.wall_seconds, record.process.user_seconds, record.process.system_seconds,
                  static_cast<double>(record.process.max_rss_kib) / 1024.0,
                  format("%.0f", record.number("vm_hwm_kib") / 1024.0).c_str(),
                  format("%.0f", record.number("rss_before_solver_kib") / 1024.0).c_str(),
                  join("factorize_run").c_str(), join("solve_run").c_str(), other.c_str());
    }
    std::ifstream load("/proc/loadavg");
    std::string load_average;
    std::getline(load, load_average);
    std::printf("\nLoad average at the end: %s.\n\n</details>\n", load_average.c_str());
  }

  DriverOptions options_;
  std::string executable_;
  std::map<Key, ChildRecord> records_;
  bool failed_ = false;
  bool check_failed_ = false;
};

/// "--key=value" arguments into a map; anything else is an error naming the argument.
std::map<std::string, std::string> parse_arguments(int argc, char** argv) {
  std::map<std::string, std::string> arguments;
  for (int i = 1; i < argc; ++i) {
    const std::string argument = argv[i];
    if (argument.rfind("--", 0) != 0) throw std::invalid_argument("unexpected argument '" + argument + "'");
    const auto equals = argument.find('=');
    if (equals == std::string::npos) {
      arguments[argument.substr(2)] = "";
    } else {
      arguments[argument.substr(2, equals - 2)] = argument.substr(equals + 1);
    }
  }
  return arguments;
}

int main_with_exceptions(int argc, char** argv) {
  std::map<std::string, std::string> arguments = parse_arguments(argc, argv);
  auto take = [&](const std::string& key) -> std::optional<std::string> {
    const auto found = arguments.find(key);
    if (found == arguments.end()) return std::nullopt;
    std::string value = found->second;
    arguments.erase(found);
    return value;
  };
  auto reject_leftovers = [&] {
    if (!arguments.empty()) {
      throw std::invalid_argument("unknown option --" + arguments.begin()->first +
                                  " (see the header of bench/solver_bench.cpp)");
    }
  };
  if (take("help")) {
    std::printf(
        "usage: solver_bench [--sizes=1e4,1e5,1e6,1e7] [--solvers=lapack,frontal,frontal-ooc,"
        "frontal-ooc-cold,band,cholmod] [--repeats=3] [--scratch-dir=/tmp] [--budget=32M]\n");
    return 0;
  }
  if (take("child")) {
    ChildOptions options;
    options.solver = take("solver").value_or("");
    options.sleepers = parse_count("--sleepers", take("sleepers").value_or(""));
    options.rhs = static_cast<int>(parse_count("--rhs", take("rhs").value_or("1")));
    options.repeats = static_cast<int>(parse_count("--repeats", take("repeats").value_or("3")));
    options.scratch_dir = take("scratch-dir").value_or("");
    options.budget_bytes = parse_bytes("--budget", take("budget").value_or("32M"));
    options.reference = take("reference").value_or("");
    reject_leftovers();
    return run_configuration(options);
  }
  DriverOptions options;
  if (auto sizes = take("sizes")) {
    options.sizes.clear();
    for (const std::string& size : split(*sizes, ',')) options.sizes.push_back(parse_count("--sizes", size));
  }
  if (auto solvers = take("solvers")) {
    options.solvers = split(*solvers, ',');
    for (const std::string& solver : options.solvers) {
      if (display_name(solver) == solver) {
        throw std::invalid_argument("--solvers: unknown solver '" + solver +
                                    "' (lapack, frontal, frontal-ooc, frontal-ooc-cold, band, cholmod)");
      }
    }
  }
  if (auto repeats = take("repeats")) options.repeats = static_cast<int>(parse_count("--repeats", *repeats));
  if (auto scratch = take("scratch-dir")) options.scratch_dir = *scratch;
  if (auto budget = take("budget")) options.budget_bytes = parse_bytes("--budget", *budget);
  reject_leftovers();
  return Driver(options).run();
}

}  // namespace
}  // namespace dati::bench

int main(int argc, char** argv) {
  try {
    return dati::bench::main_with_exceptions(argc, argv);
  } catch (const std::exception& error) {
    std::fprintf(stderr, "solver_bench: %s\n", error.what());
    return 1;
  }
}
