#pragma once
// One benchmark configuration, run inside its own child process (solver_bench --child ...).
//
// The matrix is the effective stiffness of the paper's default track (model::Config defaults, i.e.
// docs/input.md), A = K + a1 C + a0 M with Newmark's a0 = 1/(beta dt^2), a1 = gamma/(beta dt) for
// dt = time.step = 1e-4 s, beta = 1/4, gamma = 1/2, streamed by solver::TrackMatrixStream; only
// track.sleepers changes with the size.
//
// The child: builds the track; analyzes (timed once); factorizes `repeats` times (best kept); then
// `repeats` times refills the n x rhs right-hand sides (a fixed pseudo-random load per DOF and
// column, the same in every child) and solves them in ONE solve call (best kept); checks the last
// solution against the LAPACK reference file; prints its figures as "key value" lines on stdout.
// The LAPACK configuration with rhs = 5 writes that reference file (n x 5 doubles, row-major) first.
// Memory the child holds besides the solver: the n x rhs right-hand side / solution (8 n rhs bytes)
// and a 1.25 MiB buffer for the reference check.

#include <cstdint>
#include <string>

namespace dati::bench {

/// Solver configurations, by their names on the command line and in the table.
///   lapack            dpbtrf / dpbtrs on the lower band (kd = half bandwidth)
///   frontal           FrontalSolver, factor in memory (memory_budget 0)
///   frontal-ooc       FrontalSolver out of core (memory_budget = budget_bytes, scratch_dir)
///   frontal-ooc-cold  as frontal-ooc, with the scratch file's page cache dropped before every solve
///                     (fdatasync + posix_fadvise DONTNEED), so that solves read the disk
///   band              BandSolver (variable band, skyline)
///   cholmod           CholmodSolver, natural ordering
struct ChildOptions {
  std::string solver;
  std::int64_t sleepers = 0;  ///< track.sleepers
  int rhs = 1;                ///< right-hand sides per solve call (1 or 5)
  int repeats = 3;            ///< factorize and solve repetitions; the best time is reported
  std::string scratch_dir;    ///< for frontal-ooc*; empty = system temp dir
  std::uint64_t budget_bytes = std::uint64_t{32} << 20;
  std::string reference;  ///< reference solution file (written by lapack with rhs = 5)
};

/// Right-hand side entry of DOF `dof`, column `column`: a pseudo-random load in [-1e5, 1e5) N (N m
/// for rotations), a pure function of (dof, column).
double bench_load(std::int64_t dof, int column);

/// Runs the configuration, prints "key value" lines on stdout ("check" = the relative difference
/// from the reference; the driver judges it). Returns 0; throws on bad options, I/O failure or a
/// solver's exception (the caller turns it into exit code 1 and a message on stderr).
int run_configuration(const ChildOptions& options);

}  // namespace dati::bench
