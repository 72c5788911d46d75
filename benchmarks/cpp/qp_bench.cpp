/// \file qp_bench.cpp
/// C++ timing of runsim::qp::QpSolver on the footstep-like and WBC-like families
/// (generators in cpp/qp/tests/qp_test_problems.hpp): cold and warm solves along slowly varying
/// sequences of 200 problems, steady_clock around solve() only, cold and warm interleaved per
/// problem. Prints median, p10, p90, p99 (microseconds) and iterations.
///
/// Usage: qp_bench [sequences=5] [repeats=3]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "qp_test_problems.hpp"
#include "runsim/qp/qp_solver.hpp"

using runsim::qp::QpSolver;
using runsim::qp::QpStatus;
using runsim::qp::testing::QpProblem;

namespace {

double pct(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const double idx = p * (v.size() - 1);
  const size_t lo = static_cast<size_t>(idx);
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (idx - lo) * (v[hi] - v[lo]);
}

double time_solve(QpSolver& s, const QpProblem& p, QpStatus& st) {
  const auto t0 = std::chrono::steady_clock::now();
  st = s.solve(p.H, p.f, p.A_eq, p.b_eq, p.A, p.l, p.u, p.lb, p.ub);
  const auto t1 = std::chrono::steady_clock::now();
  return std::chrono::duration<double, std::micro>(t1 - t0).count();
}

void report(const char* fam, const char* mode, const std::vector<double>& t, const std::vector<double>& it, int fails) {
  std::printf("| %s | %s | %.1f | %.1f-%.1f | %.1f | %.0f (p90 %.0f) | %d |\n", fam, mode, pct(t, 0.5), pct(t, 0.1),
              pct(t, 0.9), pct(t, 0.99), pct(it, 0.5), pct(it, 0.9), fails);
}

}  // namespace

int main(int argc, char** argv) {
  const int n_seq = argc > 1 ? std::atoi(argv[1]) : 5;
  const int repeats = argc > 2 ? std::atoi(argv[2]) : 3;
  const int length = 200;
  std::printf("| family | mode | median us | p10-p90 us | p99 us | iterations median | failures |\n|---|---|---|---|---|---|---|\n");
  for (int fam = 0; fam < 3; ++fam) {
    const char* name = fam == 0 ? "footstep n=30" : fam == 1 ? "wbc n=36" : "wbc n=48";
    std::vector<double> tc, tw, ic, iw;
    int fails = 0;
    std::mt19937 rng(1234 + fam);
    for (int seq = 0; seq < n_seq; ++seq) {
      std::vector<QpProblem> probs;
      const int n = fam == 2 ? 48 : 36;
      const runsim::qp::testing::WbcSeed seed = runsim::qp::testing::wbc_seed(n, rng);
      const unsigned fseed = rng();
      for (int t = 0; t < length; ++t) {
        if (fam == 0) {
          std::mt19937 r2(fseed);  // same desired-footstep noise along the sequence
          probs.push_back(runsim::qp::testing::footstep_like(5, double(t) / length, r2, 0.05));
        } else {
          probs.push_back(runsim::qp::testing::wbc_like(n, double(t) / length, seed.D0, seed.D1, seed.ud, rng));
        }
      }
      for (int r = 0; r < repeats; ++r) {
        QpSolver warm(48, 20, 90), cold(48, 20, 90);
        cold.settings().warm_start = false;
        for (int t = 0; t < length; ++t) {
          QpStatus st;
          const double a = time_solve(cold, probs[t], st);
          fails += st != QpStatus::kOptimal;
          const double b = time_solve(warm, probs[t], st);
          fails += st != QpStatus::kOptimal;
          tc.push_back(a);
          ic.push_back(cold.iterations());
          if (t > 0) {
            tw.push_back(b);
            iw.push_back(warm.iterations());
          }
        }
      }
    }
    report(name, "cold", tc, ic, fails);
    report(name, "warm", tw, iw, 0);
  }
  return 0;
}
