// ContactSolver's dense kernels (solver/contact_solver.hpp) against the textbook loops written out
// plainly here, bit for bit: row-major Gaussian elimination with partial pivoting applied to
// the right-hand side as it goes and a row-sum back substitution; a dot-product Cholesky of the
// symmetric part and row-sum triangular solves. Sizes from 1 to beyond the 8-wide panels and 16-row
// blocks a library's kernels switch at, nonsymmetric compliances, Hertz laws and unilateral linear
// links with offsets, warm starts as in a time loop. And: solve() allocates nothing after
// construction, neither through operator new nor through malloc.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "solver/contact_solver.hpp"

#if defined(__SANITIZE_ADDRESS__)
#define DATI_COUNT_MALLOC 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define DATI_COUNT_MALLOC 0
#endif
#endif
#ifndef DATI_COUNT_MALLOC
#define DATI_COUNT_MALLOC 1
#endif

namespace {
long g_mallocs = 0;
bool g_counting = false;
}  // namespace

#if DATI_COUNT_MALLOC
// glibc: the executable's malloc replaces the library's for every caller (operator new and Eigen's
// aligned_malloc included); it counts and forwards to glibc's own allocator, so free stays valid.
extern "C" void* __libc_malloc(std::size_t bytes);
extern "C" void* __libc_calloc(std::size_t count, std::size_t bytes);
extern "C" void* __libc_realloc(void* p, std::size_t bytes);
extern "C" void* malloc(std::size_t bytes) {
  if (g_counting) ++g_mallocs;
  return __libc_malloc(bytes);
}
extern "C" void* calloc(std::size_t count, std::size_t bytes) {
  if (g_counting) ++g_mallocs;
  return __libc_calloc(count, bytes);
}
extern "C" void* realloc(void* p, std::size_t bytes) {
  if (g_counting) ++g_mallocs;
  return __libc_realloc(p, bytes);
}
#endif

namespace dati::solver {
namespace {

/// The textbook Newton of solver/contact_solver.hpp's header comment, every kernel a plain loop.
class TextbookContactSolver {
 public:
  TextbookContactSolver(const std::vector<UnilateralLaw>& laws)
      : n_(static_cast<int>(laws.size())),
        laws_(laws),
        cholesky_(laws.size() * laws.size()),
        jacobian_(laws.size() * laws.size()),
        force_(laws.size()),
        residual_(laws.size()),
        step_(laws.size()),
        trial_(laws.size()),
        work_(laws.size()) {}

  ContactSolution solve(const double* a, const double* delta_free, double* delta, double* force) {
    const int n = n_;
    ContactSolution solution;
    factor_symmetric_part(a);
    double* r = residual_.data();
    const auto relative = [&](const double* d, const double* res) {
      const double s = scale(a, delta_free, d);
      const double norm = max_abs(res);
      return s > 0.0 ? norm / s : norm;
    };
    residual(a, delta_free, delta, r);
    double rel = relative(delta, r);
    int iteration = 0;
    const ContactSolverOptions options;
    for (; iteration < options.max_iterations && rel > options.target_residual; ++iteration) {
      newton_direction(a, delta);
      if (!line_search(a, delta_free, delta)) break;
      for (int i = 0; i < n; ++i) {
        delta[i] = trial_[at(i)];
        r[i] = force_[at(i)];
      }
      rel = relative(delta, r);
    }
    for (int i = 0; i < n; ++i) force[i] = laws_[at(i)].force(delta[i]);
    solution.iterations = iteration;
    solution.relative_residual = rel;
    solution.converged = rel <= options.required_residual;
    return solution;
  }

 private:
  std::size_t at(int i) const { return static_cast<std::size_t>(i); }
  std::size_t at(int i, int j) const { return at(i) * at(n_) + at(j); }
  double max_abs(const double* x) const {
    double m = 0.0;
    for (int i = 0; i < n_; ++i) m = std::max(m, std::abs(x[i]));
    return m;
  }
  void residual(const double* a, const double* delta_free, const double* delta, double* out) const {
    for (int i = 0; i < n_; ++i) {
      double sum = delta[i] - delta_free[i];
      for (int j = 0; j < n_; ++j) sum += a[at(i, j)] * laws_[at(j)].force(delta[j]);
      out[i] = sum;
    }
  }
  double scale(const double* a, const double* delta_free, const double* delta) const {
    double s = std::max(max_abs(delta), max_abs(delta_free));
    for (int i = 0; i < n_; ++i) {
      double sum = 0.0;
      for (int j = 0; j < n_; ++j) sum += a[at(i, j)] * laws_[at(j)].force(delta[j]);
      s = std::max(s, std::abs(sum));
    }
    return s;
  }
  void factor_symmetric_part(const double* a) {
    for (int i = 0; i < n_; ++i) {
      for (int j = 0; j <= i; ++j) {
        double sum = 0.5 * (a[at(i, j)] + a[at(j, i)]);
        for (int k = 0; k < j; ++k) sum -= cholesky_[at(i, k)] * cholesky_[at(j, k)];
        cholesky_[at(i, j)] = i == j ? std::sqrt(sum) : sum / cholesky_[at(j, j)];
      }
    }
  }
  double merit(const double* delta_free, const double* delta) {
    double quadratic = 0.0, potential = 0.0;
    for (int i = 0; i < n_; ++i) {
      double z = delta[i] - delta_free[i];
      for (int k = 0; k < i; ++k) z -= cholesky_[at(i, k)] * work_[at(k)];
      z /= cholesky_[at(i, i)];
      work_[at(i)] = z;
      quadratic += z * z;
      potential += laws_[at(i)].energy(delta[i]);
    }
    return 0.5 * quadratic + potential;
  }
  void newton_direction(const double* a, const double* delta) {
    double* p = step_.data();
    for (int i = 0; i < n_; ++i) {
      for (int j = 0; j < n_; ++j)
        jacobian_[at(i, j)] = a[at(i, j)] * laws_[at(j)].stiffness(delta[j]) + (i == j ? 1.0 : 0.0);
      p[i] = -residual_[at(i)];
    }
    for (int k = 0; k < n_; ++k) {
      int pivot = k;
      for (int i = k + 1; i < n_; ++i) {
        if (std::abs(jacobian_[at(i, k)]) > std::abs(jacobian_[at(pivot, k)])) pivot = i;
      }
      if (pivot != k) {
        for (int j = 0; j < n_; ++j) std::swap(jacobian_[at(k, j)], jacobian_[at(pivot, j)]);
        std::swap(p[k], p[pivot]);
      }
      for (int i = k + 1; i < n_; ++i) {
        const double factor = jacobian_[at(i, k)] / jacobian_[at(k, k)];
        for (int j = k + 1; j < n_; ++j) jacobian_[at(i, j)] -= factor * jacobian_[at(k, j)];
        p[i] -= factor * p[k];
      }
    }
    for (int i = n_ - 1; i >= 0; --i) {
      double sum = p[i];
      for (int j = i + 1; j < n_; ++j) sum -= jacobian_[at(i, j)] * p[j];
      p[i] = sum / jacobian_[at(i, i)];
    }
  }
  double merit_slope() {
    for (int i = 0; i < n_; ++i) {
      double z = residual_[at(i)];
      for (int k = 0; k < i; ++k) z -= cholesky_[at(i, k)] * work_[at(k)];
      work_[at(i)] = z / cholesky_[at(i, i)];
    }
    for (int i = n_ - 1; i >= 0; --i) {
      double z = work_[at(i)];
      for (int k = i + 1; k < n_; ++k) z -= cholesky_[at(k, i)] * work_[at(k)];
      work_[at(i)] = z / cholesky_[at(i, i)];
    }
    double slope = 0.0;
    for (int i = 0; i < n_; ++i) slope += work_[at(i)] * step_[at(i)];
    return slope;
  }
  bool line_search(const double* a, const double* delta_free, const double* delta) {
    const double residual_norm = max_abs(residual_.data());
    const double e0 = merit(delta_free, delta);
    const double slope = merit_slope();
    double t = 1.0;
    for (int halving = 0; halving < 60; ++halving, t *= 0.5) {
      for (int i = 0; i < n_; ++i) trial_[at(i)] = delta[i] + t * step_[at(i)];
      residual(a, delta_free, trial_.data(), force_.data());
      if (max_abs(force_.data()) < residual_norm) return true;
      if (merit(delta_free, trial_.data()) <= e0 + 1e-4 * t * slope) return true;
    }
    return false;
  }

  int n_;
  std::vector<UnilateralLaw> laws_;
  std::vector<double> cholesky_, jacobian_, force_, residual_, step_, trial_, work_;
};

/// A step's problem of n unknowns: compliance ~3e-10 m/N, coupled, nonsymmetric (the rail kink's
/// inertia terms), row-major; wheels with Hertz laws, the rest unilateral links with offsets.
struct Problem {
  std::vector<double> compliance;
  std::vector<UnilateralLaw> laws;
};

Problem random_problem(int n, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  Eigen::MatrixXd b = Eigen::MatrixXd::NullaryExpr(n, n, [&] { return uniform(random); });
  Eigen::MatrixXd s = Eigen::MatrixXd::NullaryExpr(n, n, [&] { return uniform(random); });
  const Eigen::MatrixXd a =
      3e-10 * (Eigen::MatrixXd::Identity(n, n) + 0.3 * b * b.transpose() / n + 0.02 * (s - s.transpose()));
  Problem problem;
  problem.compliance.resize(static_cast<std::size_t>(n) * static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) problem.compliance[static_cast<std::size_t>(i * n + j)] = a(i, j);
  }
  for (int i = 0; i < n; ++i) {
    UnilateralLaw law;
    if (i % 3 != 2) {
      law.kind = UnilateralLaw::Kind::Hertz;
      law.coefficient = 8.6e10 * (1.0 + 0.2 * uniform(random));
    } else {
      law.kind = UnilateralLaw::Kind::Linear;
      law.coefficient = 1e8 * (1.0 + 0.5 * uniform(random));
      law.offset = 2e3 * uniform(random);
    }
    problem.laws.push_back(law);
  }
  return problem;
}

ContactSolver make_solver(const Problem& problem) {
  ContactSolver solver(static_cast<int>(problem.laws.size()));
  for (std::size_t i = 0; i < problem.laws.size(); ++i) solver.law(static_cast<int>(i)) = problem.laws[i];
  return solver;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

TEST(ContactSolverKernels, BitwiseTheTextbookLoopsForEverySize) {
  for (const int n : {1, 2, 3, 4, 5, 7, 8, 9, 12, 16, 17, 20, 24, 33, 40}) {
    for (unsigned seed = 1; seed <= 6; ++seed) {
      const Problem problem = random_problem(n, 1000u * static_cast<unsigned>(n) + seed);
      ContactSolver solver = make_solver(problem);
      TextbookContactSolver textbook(problem.laws);
      std::mt19937 random(seed);
      std::uniform_real_distribution<double> free_compression(-3e-5, 1.2e-4);
      const auto size = static_cast<std::size_t>(n);
      std::vector<double> delta_free(size), delta(size, 0.0), expected_delta(size, 0.0), force(size),
          expected_force(size);
      for (int step = 0; step < 12; ++step) {  // warm starts, as from step to step of a run
        for (double& d : delta_free) d = free_compression(random);
        const ContactSolution got =
            solver.solve(problem.compliance.data(), delta_free.data(), delta.data(), force.data());
        const ContactSolution expected = textbook.solve(problem.compliance.data(), delta_free.data(),
                                                        expected_delta.data(), expected_force.data());
        SCOPED_TRACE(testing::Message() << "n = " << n << ", seed " << seed << ", step " << step);
        ASSERT_TRUE(expected.converged);
        EXPECT_EQ(got.iterations, expected.iterations);
        EXPECT_EQ(std::memcmp(&got.relative_residual, &expected.relative_residual, sizeof(double)), 0)
            << got.relative_residual << " vs " << expected.relative_residual;
        ASSERT_TRUE(same_bits(delta, expected_delta));
        ASSERT_TRUE(same_bits(force, expected_force));
      }
    }
  }
}

TEST(ContactSolverKernels, SolveAllocatesNothingAfterConstruction) {
  if (!DATI_COUNT_MALLOC) GTEST_SKIP() << "malloc is the sanitizer's here";
  // The kernels compiled for 4 and 8 unknowns, and the general ones (20).
  for (const int n : {4, 8, 20}) {
    SCOPED_TRACE("n = " + std::to_string(n));
    const Problem problem = random_problem(n, 7);
    ContactSolver solver = make_solver(problem);
    std::vector<double> delta_free(static_cast<std::size_t>(n), 8e-5),
        delta(static_cast<std::size_t>(n), 0.0), force(static_cast<std::size_t>(n));
    // The counter sees this test's own allocations: a std::vector made while counting is one.
    g_mallocs = 0;
    g_counting = true;
    std::vector<double> probe(3);
    g_counting = false;
    ASSERT_GE(g_mallocs, 1) << "malloc is not counted";
    g_mallocs = 0;
    g_counting = true;
    for (int step = 0; step < 4; ++step) {
      delta_free[static_cast<std::size_t>(step)] = -1e-5;  // a different active set each solve
      (void)solver.solve(problem.compliance.data(), delta_free.data(), delta.data(), force.data());
    }
    g_counting = false;
    EXPECT_EQ(g_mallocs, 0);
  }
}

}  // namespace
}  // namespace dati::solver
