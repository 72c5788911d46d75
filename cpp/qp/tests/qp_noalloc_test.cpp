/// \file qp_noalloc_test.cpp
/// Proof that QpSolver::solve() does not allocate once sized: this target compiles the solver
/// source with EIGEN_RUNTIME_NO_MALLOC and NDEBUG undefined (any Eigen heap allocation asserts)
/// and also replaces the global operator new to count every C++ heap allocation.
#include <gtest/gtest.h>

#pragma GCC diagnostic ignored "-Wmismatched-new-delete"  // new/delete below are malloc/free

#include <atomic>
#include <cstdlib>
#include <new>
#include <random>

#include "qp_test_problems.hpp"
#include "runsim/qp/qp_solver.hpp"

namespace {
std::atomic<long> g_news{0};
std::atomic<bool> g_counting{false};
}  // namespace

// replaced global allocation functions (malloc-based, so free() is the matching release)
void* operator new(std::size_t size) {
  if (g_counting.load()) g_news.fetch_add(1);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) {
  if (g_counting.load()) g_news.fetch_add(1);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace runsim::qp {
namespace {

using testing::QpProblem;

/// Run solve() with both guards on; returns the number of operator-new calls inside.
long guarded_solve(QpSolver& s, const QpProblem& p, QpStatus& st) {
  g_news = 0;
  g_counting = true;
  Eigen::internal::set_is_malloc_allowed(false);
  st = s.solve(p.H, p.f, p.A_eq, p.b_eq, p.A, p.l, p.u, p.lb, p.ub);
  Eigen::internal::set_is_malloc_allowed(true);
  g_counting = false;
  return g_news.load();
}

TEST(QpSolverNoAlloc, CountingAllocatorWorks) {
  // the counter must see an allocation, or a zero below would prove nothing
  g_news = 0;
  g_counting = true;
  int* volatile leak = new int(3);
  g_counting = false;
  delete leak;
  EXPECT_EQ(g_news.load(), 1);
#ifndef EIGEN_RUNTIME_NO_MALLOC
  FAIL() << "EIGEN_RUNTIME_NO_MALLOC must be defined for this target";
#endif
#ifdef NDEBUG
  FAIL() << "NDEBUG must be undefined for this target (eigen_assert would vanish)";
#endif
}

TEST(QpSolverNoAlloc, SolvePathsDoNotAllocate) {
  std::mt19937 rng(21);
  QpSolver s(48, 20, 90);
  QpStatus st;
  // cold and warm solves of the footstep and WBC families (add, drop, warm-start paths)
  for (int t = 0; t < 50; ++t) {
    const QpProblem p = testing::footstep_like(5, t / 50.0, rng, 0.1);
    EXPECT_EQ(guarded_solve(s, p, st), 0);
    EXPECT_EQ(st, QpStatus::kOptimal);
  }
  const testing::WbcSeed seed = testing::wbc_seed(48, rng);
  for (int t = 0; t < 50; ++t) {
    const QpProblem p = testing::wbc_like(48, t / 50.0, seed.D0, seed.D1, seed.ud, rng);
    EXPECT_EQ(guarded_solve(s, p, st), 0);
    EXPECT_EQ(st, QpStatus::kOptimal);
  }
  // known-solution problems with equalities, drops on warm start, a wrong warm start
  for (int t = 0; t < 50; ++t) {
    const auto k = testing::known_solution(40, 10, 80, 8, 8, true, 1e3, rng);
    Eigen::VectorXi wa = Eigen::VectorXi::Ones(80), wb = -Eigen::VectorXi::Ones(40);
    s.set_warm_start(wa, wb);
    EXPECT_EQ(guarded_solve(s, k.qp, st), 0);
    EXPECT_EQ(st, QpStatus::kOptimal);
  }
  // ill-conditioned problems: verification, iterative refinement, re-factorisation, the
  // return into the active-set loop, INACCURATE (an unreachable accuracy_tol) and the
  // proximal shift of a lost pivot
  for (int t = 0; t < 40; ++t) {
    const auto k = testing::ill_conditioned(36, 72, t % 16, t % 2 == 1, t % 5, t % 3 == 0 ? 1e14 : 1e11,
                                            t % 4 == 3, true, rng);
    EXPECT_EQ(guarded_solve(s, k.qp, st), 0);
    EXPECT_TRUE(st == QpStatus::kOptimal || st == QpStatus::kInaccurate);
    EXPECT_GT(s.kkt().refinement_steps, 0);
  }
  {
    const auto k = testing::ill_conditioned(36, 72, 8, false, 0, 1e10, false, true, rng);
    s.settings().accuracy_tol = 0.0;
    EXPECT_EQ(guarded_solve(s, k.qp, st), 0);
    EXPECT_EQ(st, QpStatus::kInaccurate);
    EXPECT_TRUE(s.kkt().refactorized);
    s.settings().accuracy_tol = QpSettings{}.accuracy_tol;
    auto k2 = k;
    const Mat B = testing::random_mat(36, 30, rng);
    k2.qp.H = B * B.transpose();
    EXPECT_EQ(guarded_solve(s, k2.qp, st), 0);
    EXPECT_GT(s.kkt().proximal_shift, 0.0);
  }
  // infeasible, invalid and not-positive-definite paths
  QpProblem p = testing::known_solution(10, 0, 5, 1, 0, false, 10, rng).qp;
  p.A.row(1) = p.A.row(0);
  p.l[0] = 1.0;
  p.u[0] = 2.0;
  p.l[1] = 3.0;
  p.u[1] = 4.0;
  QpSolver s2(10, 0, 5);
  EXPECT_EQ(guarded_solve(s2, p, st), 0);
  EXPECT_EQ(st, QpStatus::kInfeasible);
  p.H(0, 0) = std::nan("");
  EXPECT_EQ(guarded_solve(s2, p, st), 0);
  EXPECT_EQ(st, QpStatus::kInvalidInput);
  p.H = -Mat::Identity(10, 10);
  EXPECT_EQ(guarded_solve(s2, p, st), 0);
  EXPECT_EQ(st, QpStatus::kNotPositiveDefinite);
}

}  // namespace
}  // namespace runsim::qp
