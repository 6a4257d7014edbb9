#include "bench/bench_child.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <limits>
#include <memory>
#include <stdexcept>
#include <system_error>
#include <vector>

#include "bench/lapack_band.hpp"
#include "bench/process.hpp"
#include "model/track.hpp"
#include "solver/frontal_solver.hpp"
#include "solver/linear_solver.hpp"
#include "solver/newmark.hpp"
#include "solver/track_matrix.hpp"

namespace dati::bench {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

/// CPU time of the whole process (all threads, user + system), s: next to a wall time it shows
/// whether the process was waiting (disk, or other processes on the 2 shared cores).
double process_cpu_seconds() {
  timespec time{};
  ::clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &time);
  return static_cast<double>(time.tv_sec) + 1e-9 * static_cast<double>(time.tv_nsec);
}

/// CPU time of the calling thread alone, s: next to the process's CPU time it separates the
/// solver's own work from the scratch store's I/O thread.
double thread_cpu_seconds() {
  timespec time{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &time);
  return static_cast<double>(time.tv_sec) + 1e-9 * static_cast<double>(time.tv_nsec);
}

/// System (kernel) CPU time of the process, s (getrusage, microsecond resolution): page faults on
/// fresh memory and I/O system calls land here.
double process_system_seconds() {
  rusage usage{};
  ::getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_stime.tv_sec) + 1e-6 * static_cast<double>(usage.ru_stime.tv_usec);
}

/// The best (smallest wall time) of repeated measurements, with the CPU and system times of that run.
struct Best {
  double wall = std::numeric_limits<double>::infinity();
  double cpu = 0.0;
  double thread_cpu = 0.0;  ///< the calling thread's CPU time of the best run
  double system = 0.0;
  double first = std::nan("");  ///< wall time of the first measurement (fresh memory, cold caches)
  Clock::time_point wall_start;
  double cpu_start = 0.0;
  double thread_cpu_start = 0.0;
  double system_start = 0.0;
  void start() {
    system_start = process_system_seconds();
    cpu_start = process_cpu_seconds();
    thread_cpu_start = thread_cpu_seconds();
    wall_start = Clock::now();
  }
  /// Ends a measurement; returns its wall time.
  double stop() {
    const double elapsed = seconds_since(wall_start);
    const double cpu_elapsed = process_cpu_seconds() - cpu_start;
    const double thread_elapsed = thread_cpu_seconds() - thread_cpu_start;
    const double system_elapsed = process_system_seconds() - system_start;
    if (std::isnan(first)) first = elapsed;
    if (elapsed < wall) {
      wall = elapsed;
      cpu = cpu_elapsed;
      thread_cpu = thread_elapsed;
      system = system_elapsed;
    }
    return elapsed;
  }
};

/// Columns of the reference file: the largest right-hand-side count of the benchmark.
constexpr int kReferenceColumns = 5;
/// Rows per read of the reference file: 32768 x 5 doubles = 1.25 MiB of buffer.
constexpr std::int64_t kChunkRows = 32768;

[[noreturn]] void throw_errno(const std::string& what, const std::string& path) {
  throw std::system_error(errno, std::generic_category(), what + " " + path);
}

/// A file descriptor closed on scope exit.
class FileDescriptor {
 public:
  FileDescriptor(const std::string& path, int flags, mode_t mode = 0)
      : fd_(::open(path.c_str(), flags, mode)) {
    if (fd_ < 0) throw_errno("open", path);
  }
  ~FileDescriptor() { ::close(fd_); }
  FileDescriptor(const FileDescriptor&) = delete;
  FileDescriptor& operator=(const FileDescriptor&) = delete;
  int get() const { return fd_; }

 private:
  int fd_;
};

void put(const char* key, double value) {
  std::printf("%s %.9g\n", key, value);
}
void put(const char* key, std::int64_t value) {
  std::printf("%s %lld\n", key, static_cast<long long>(value));
}
void put(const char* key, std::uint64_t value) {
  std::printf("%s %llu\n", key, static_cast<unsigned long long>(value));
}
void put(const char* key, const std::string& value) {
  std::printf("%s %s\n", key, value.c_str());
}

/// Writes the LAPACK solution (n x 5, column-major, leading dimension n) as n x 5 row-major doubles.
void write_reference(const std::string& path, std::int64_t n, const double* solution) {
  FileDescriptor file(path, O_WRONLY | O_CREAT | O_TRUNC, 0600);
  std::vector<double> rows(static_cast<std::size_t>(kChunkRows * kReferenceColumns));
  for (std::int64_t first = 0; first < n; first += kChunkRows) {
    const std::int64_t count = std::min(kChunkRows, n - first);
    for (std::int64_t i = 0; i < count; ++i) {
      for (int c = 0; c < kReferenceColumns; ++c) {
        rows[static_cast<std::size_t>(i * kReferenceColumns + c)] = solution[(first + i) + c * n];
      }
    }
    const auto bytes = static_cast<std::size_t>(count * kReferenceColumns) * sizeof(double);
    const auto offset = static_cast<off_t>(first * kReferenceColumns) * static_cast<off_t>(sizeof(double));
    if (::pwrite(file.get(), rows.data(), bytes, offset) != static_cast<ssize_t>(bytes)) {
      throw_errno("pwrite (short or failed) at offset " + std::to_string(offset) + " of", path);
    }
  }
}

/// max over the k columns of |x_c - ref_c|_2 / |ref_c|_2, ref = the first k columns of the
/// reference file; at(i, c) reads the solution under test. Reads the file in 1.25 MiB chunks.
template <class At>
double compare_with_reference(const std::string& path, std::int64_t n, int k, At at) {
  FileDescriptor file(path, O_RDONLY);
  std::vector<double> rows(static_cast<std::size_t>(kChunkRows * kReferenceColumns));
  std::vector<double> difference(static_cast<std::size_t>(k), 0.0);
  std::vector<double> norm(static_cast<std::size_t>(k), 0.0);
  for (std::int64_t first = 0; first < n; first += kChunkRows) {
    const std::int64_t count = std::min(kChunkRows, n - first);
    const auto bytes = static_cast<std::size_t>(count * kReferenceColumns) * sizeof(double);
    const auto offset = static_cast<off_t>(first * kReferenceColumns) * static_cast<off_t>(sizeof(double));
    if (::pread(file.get(), rows.data(), bytes, offset) != static_cast<ssize_t>(bytes)) {
      throw_errno("pread (short or failed) at offset " + std::to_string(offset) + " of", path);
    }
    for (std::int64_t i = 0; i < count; ++i) {
      for (int c = 0; c < k; ++c) {
        const double reference = rows[static_cast<std::size_t>(i * kReferenceColumns + c)];
        const double delta = at(first + i, c) - reference;
        difference[static_cast<std::size_t>(c)] += delta * delta;
        norm[static_cast<std::size_t>(c)] += reference * reference;
      }
    }
  }
  double worst = 0.0;
  for (int c = 0; c < k; ++c) {
    const double relative =
        std::sqrt(difference[static_cast<std::size_t>(c)] / norm[static_cast<std::size_t>(c)]);
    worst = std::isnan(relative) ? relative : std::max(worst, relative);
  }
  return worst;
}

/// Fraction of the file's pages in the page cache (mincore on a read-only mapping; mapping faults
/// nothing in). -1 if the file is empty.
double page_cache_fraction(const std::string& path) {
  FileDescriptor file(path, O_RDONLY);
  const off_t size = ::lseek(file.get(), 0, SEEK_END);
  if (size <= 0) return -1.0;
  void* mapping = ::mmap(nullptr, static_cast<std::size_t>(size), PROT_READ, MAP_SHARED, file.get(), 0);
  if (mapping == MAP_FAILED) throw_errno("mmap", path);
  const long page = ::sysconf(_SC_PAGESIZE);
  const auto pages = static_cast<std::size_t>((size + page - 1) / page);
  std::vector<unsigned char> resident(pages);
  const int status = ::mincore(mapping, static_cast<std::size_t>(size), resident.data());
  ::munmap(mapping, static_cast<std::size_t>(size));
  if (status != 0) throw_errno("mincore", path);
  std::size_t cached = 0;
  for (const unsigned char flag : resident) cached += flag & 1u;
  return static_cast<double>(cached) / static_cast<double>(pages);
}

/// Writes the file's dirty pages back and drops its pages from the page cache, so that the next
/// read goes to the device (as far as the virtual machine's host lets it).
void drop_page_cache(const std::string& path) {
  FileDescriptor file(path, O_RDONLY);
  if (::fdatasync(file.get()) != 0) throw_errno("fdatasync", path);
  const int advice = ::posix_fadvise(file.get(), 0, 0, POSIX_FADV_DONTNEED);
  if (advice != 0) {
    errno = advice;
    throw_errno("posix_fadvise DONTNEED", path);
  }
}

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

int lapack_configuration(const ChildOptions& options, const solver::TrackMatrixStream& stream) {
  const std::int64_t n = stream.dof_count();
  const int k = options.rhs;
  auto start = Clock::now();
  LapackBandCholesky lapack(stream);
  put("analyze_s", seconds_since(start));
  put("front", lapack.half_bandwidth());
  put("factor_bytes", lapack.factor_bytes());

  std::vector<double> b(static_cast<std::size_t>(n * k));  // column-major n x k
  auto fill = [&] {
    for (int c = 0; c < k; ++c) {
      for (std::int64_t i = 0; i < n; ++i) b[static_cast<std::size_t>(i + c * n)] = bench_load(i, c);
    }
  };
  fill();
  put("rhs_bytes", static_cast<std::uint64_t>(b.size() * sizeof(double)));

  Best assemble;
  Best factorize;
  for (int r = 0; r < options.repeats; ++r) {
    assemble.start();
    lapack.assemble(stream);
    assemble.stop();
    factorize.start();
    lapack.factorize();
    std::printf("factorize_run %.9g\n", factorize.stop());
  }
  put("assemble_s", assemble.wall);
  put("assemble_first_s", assemble.first);
  put("factorize_s", factorize.wall);
  put("factorize_first_s", factorize.first);
  put("factorize_cpu_s", factorize.cpu);
  put("factorize_sys_s", factorize.system);

  Best solve;
  for (int r = 0; r < options.repeats; ++r) {
    fill();
    solve.start();
    lapack.solve(b.data(), k);
    std::printf("solve_run %.9g\n", solve.stop());
  }
  put("solve_s", solve.wall);
  put("solve_cpu_s", solve.cpu);
  put("solve_sys_s", solve.system);

  // The reference must itself be right: its residual against the assembled band, per column
  // |A x - b| / |b|, computed without extra n-sized storage.
  lapack.assemble(stream);
  double residual = 0.0;
  for (int c = 0; c < k; ++c) {
    const double* x = b.data() + static_cast<std::ptrdiff_t>(c) * n;
    double squared = 0.0;
    double load_squared = 0.0;
    for (std::int64_t i = 0; i < n; ++i) {
      const double load = bench_load(i, c);
      const double r = lapack.row_product(i, x) - load;
      squared += r * r;
      load_squared += load * load;
    }
    residual = std::max(residual, std::sqrt(squared / load_squared));
  }
  put("residual", residual);

  if (k == kReferenceColumns && !options.reference.empty()) {
    write_reference(options.reference, n, b.data());
    put("check", 0.0);
    put("reference_written", options.reference);
  } else if (!options.reference.empty()) {
    put("check", compare_with_reference(options.reference, n, k, [&](std::int64_t i, int c) {
          return b[static_cast<std::size_t>(i + c * n)];
        }));
  }
  return 0;
}

std::unique_ptr<solver::LinearSolver> make_solver(const ChildOptions& options) {
  model::SolverParams params;
  params.scratch_dir = options.scratch_dir;
  if (options.solver == "frontal") {
    params.type = model::SolverType::Frontal;
    params.memory_budget = 0;
  } else if (options.solver == "frontal-ooc" || options.solver == "frontal-ooc-cold") {
    params.type = model::SolverType::Frontal;
    params.memory_budget = options.budget_bytes;
  } else if (options.solver == "band") {
    params.type = model::SolverType::Band;
  } else if (options.solver == "cholmod") {
    params.type = model::SolverType::Cholmod;  // the factory's CholmodSolver orders naturally
  } else {
    throw std::invalid_argument("--solver=" + options.solver +
                                ": expected lapack, frontal, frontal-ooc, frontal-ooc-cold, band or cholmod");
  }
  return solver::make_linear_solver(params);
}

int solver_configuration(const ChildOptions& options, const solver::TrackMatrixStream& stream) {
  const std::int64_t n = stream.dof_count();
  const int k = options.rhs;
  const bool cold = options.solver == "frontal-ooc-cold";
  std::unique_ptr<solver::LinearSolver> linear_solver = make_solver(options);
  auto start = Clock::now();
  linear_solver->analyze(stream);
  put("analyze_s", seconds_since(start));

  solver::RhsMatrix x(n, k);
  auto fill = [&] {
    double* const data = x.data();
    for (std::int64_t i = 0; i < n; ++i) {
      for (int c = 0; c < k; ++c) data[i * k + c] = bench_load(i, c);
    }
  };
  fill();
  put("rhs_bytes", static_cast<std::uint64_t>(x.size()) * sizeof(double));

  Best factorize;
  for (int r = 0; r < options.repeats; ++r) {
    factorize.start();
    linear_solver->factorize(stream);
    std::printf("factorize_run %.9g\n", factorize.stop());
  }
  put("factorize_s", factorize.wall);
  put("factorize_first_s", factorize.first);
  put("factorize_cpu_s", factorize.cpu);
  put("factorize_sys_s", factorize.system);

  std::string scratch_path;
  if (const auto* frontal = dynamic_cast<const solver::FrontalSolver*>(linear_solver.get())) {
    scratch_path = frontal->scratch_path().string();
  }
  if (!scratch_path.empty()) put("cached_after_factorize", page_cache_fraction(scratch_path));

  Best solve;
  std::uint64_t read_per_solve = 0;
  for (int r = 0; r < options.repeats; ++r) {
    fill();
    if (cold) {
      drop_page_cache(scratch_path);
      std::printf("cached_before_solve %.4f\n", page_cache_fraction(scratch_path));
    }
    const std::uint64_t read_before = linear_solver->statistics().scratch_bytes_read;
    solve.start();
    linear_solver->solve(x);
    const double elapsed = solve.stop();
    read_per_solve = linear_solver->statistics().scratch_bytes_read - read_before;
    std::printf("solve_run %.9g\n", elapsed);
  }
  put("solve_s", solve.wall);
  put("solve_cpu_s", solve.cpu);
  put("solve_thread_cpu_s", solve.thread_cpu);
  put("solve_sys_s", solve.system);
  put("scratch_read_per_solve_bytes", read_per_solve);

  const solver::SolverStatistics statistics = linear_solver->statistics();
  put("front", statistics.max_front);
  put("factor_bytes", statistics.factor_bytes);
  put("predicted_factor_bytes", statistics.predicted_factor_bytes);
  put("scratch_written_bytes", statistics.scratch_bytes_written);
  if (!options.reference.empty()) {
    const double* const data = x.data();
    put("check", compare_with_reference(options.reference, n, k,
                                        [&](std::int64_t i, int c) { return data[i * k + c]; }));
  }
  return 0;
}

}  // namespace

double bench_load(std::int64_t dof, int column) {
  const std::uint64_t bits =
      splitmix64(static_cast<std::uint64_t>(dof) * 8u + static_cast<std::uint64_t>(column));
  const double unit = static_cast<double>(bits >> 11) * 0x1.0p-53;  // [0, 1)
  return (2.0 * unit - 1.0) * 1e5;
}

int run_configuration(const ChildOptions& options) {
  if (options.rhs < 1 || options.rhs > kReferenceColumns) {
    throw std::invalid_argument("--rhs=" + std::to_string(options.rhs) + ": expected 1 .. 5");
  }
  if (options.repeats < 1)
    throw std::invalid_argument("--repeats=" + std::to_string(options.repeats) + ": expected >= 1");
  model::Config config;  // docs/input.md defaults
  config.track.sleepers = options.sleepers;
  const model::Track track(config);
  const solver::Newmark newmark(config.time.step, config.time.newmark_beta, config.time.newmark_gamma);
  const solver::TrackMatrixStream stream(track, 1.0, newmark.a1(), newmark.a0());
  put("solver", options.solver);
  put("n", static_cast<std::int64_t>(stream.dof_count()));
  put("sleepers", options.sleepers);
  put("rhs", static_cast<std::int64_t>(options.rhs));
  put("repeats", static_cast<std::int64_t>(options.repeats));
  {
    std::ifstream load("/proc/loadavg");
    std::string one_minute;
    load >> one_minute;
    put("load_at_start", one_minute);
  }
  put("rss_before_solver_kib", static_cast<std::int64_t>(proc_status_kib("VmRSS")));

  const int status = options.solver == "lapack" ? lapack_configuration(options, stream)
                                                : solver_configuration(options, stream);
  put("vm_hwm_kib", static_cast<std::int64_t>(proc_status_kib("VmHWM")));
  std::fflush(stdout);
  return status;
}

}  // namespace dati::bench
