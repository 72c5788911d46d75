/// \file qp_bench.cpp
/// C++ timing of runsim::qp::QpSolver on the footstep-like and WBC-like families
/// (generators in cpp/qp/tests/qp_test_problems.hpp): cold and warm solves along slowly varying
/// sequences of 200 problems, steady_clock around solve() only, cold and warm interleaved per
/// problem. Prints median, p10, p90, p99 (microseconds) and iterations.
///
/// Usage: qp_bench [sequences=5] [repeats=3]
///        qp_bench --replay FILE [repeats=5] [mode=both|warm|cold] [family name part]
///        qp_bench --dump-footstep FILE [push_dvy_mps=0] [t_start_s=5] [ticks=300]
///
/// --replay: the problems written by `bench_qp.py --dump-replay FILE` (every family of the
/// Python benchmark, the closed-loop captures included), each sequence solved by a persistent
/// warm solver and a truly cold one (reset() before each solve), interleaved per problem (the
/// first problem of a sequence untimed), `repeats` passes; prints per family the median and
/// p10-p90 of each (us), hot caches (no Python, no other solver in between). mode=warm or
/// cold solves only that runner (for perf record). With QP_BENCH_ROW_MAJOR=1 in the
/// environment the constraint matrices go in row-major through solve_row_major (the path of
/// the Python binding and so of bench_qp.py).
///
/// --dump-footstep (built when runsim::planner exists): runs the C++ RunningPlanner (default
/// PlannerParams with footstep_mode kOptimal) in the ideal-tracking loop of the planner
/// tests (the reference at t + dt is the next measured state) for t_start_s + ticks ms, with
/// an optional lateral CoM velocity kick push_dvy_mps at t_start_s (a push), and writes the
/// condensed footstep QP that the planner solved at each of the last `ticks` ticks, exactly as
/// it handed it to QpSolver, plus the planner's own solution, to FILE (raw float64 records,
/// read by benchmarks/python/bench_qp.py --import-footstep). The planner's QP workspace is
/// private: this benchmark-only translation unit reads it by compiling the planner headers
/// with `private` defined as `public` (same layout; no planner source is changed).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "qp_test_problems.hpp"
#include "runsim/qp/qp_solver.hpp"

#ifdef RUNSIM_QP_BENCH_PLANNER
#include <array>
#include <map>
#include <optional>
#include <sstream>
#define private public
#include "runsim/planner/footstep_qp.hpp"
#include "runsim/planner/running_planner.hpp"
#undef private
#endif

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

/// The constraint matrices of a replayed problem in row-major storage (what the Python
/// binding hands to QpSolver::solve_row_major for C-order numpy arrays).
struct RowCopy {
  Eigen::Matrix<double, -1, -1, Eigen::RowMajor> A_eq, A;
};

double time_solve_row(QpSolver& s, const QpProblem& p, const RowCopy& r, QpStatus& st) {
  const auto t0 = std::chrono::steady_clock::now();
  st = s.solve_row_major(p.H, p.f, r.A_eq, p.b_eq, r.A, p.l, p.u, p.lb, p.ub);
  const auto t1 = std::chrono::steady_clock::now();
  return std::chrono::duration<double, std::micro>(t1 - t0).count();
}

void report(const char* fam, const char* mode, const std::vector<double>& t, const std::vector<double>& it, int fails) {
  std::printf("| %s | %s | %.1f | %.1f-%.1f | %.1f | %.0f (p90 %.0f) | %d |\n", fam, mode, pct(t, 0.5), pct(t, 0.1),
              pct(t, 0.9), pct(t, 0.99), pct(it, 0.5), pct(it, 0.9), fails);
}

#ifdef RUNSIM_QP_BENCH_PLANNER
/// See the file comment (--dump-footstep). Record: n, n_eq, n_in, tick, then H (n x n,
/// column-major), f, A_eq (row-major), b_eq, A (row-major), l, u, lb, ub, x_planner (n).
int dump_footstep(const char* path, double push_dvy, double t_start, int ticks) {
  using namespace runsim::planner;
  PlannerParams params;
  params.footstep_mode = FootstepMode::kOptimal;  // the footstep/CoP QP of thesis ch. 4
  RunningPlanner planner(params);
  const double dt = params.dt_s;
  PlannerInput in;
  in.com_pos = runsim::Vec3(0.0, 0.0, 0.85);
  in.com_vel = runsim::Vec3(0.5, 0.0, 0.0);
  in.foot_pos[0] = runsim::Vec3(0.0, 0.1, 0.0);
  in.foot_pos[1] = runsim::Vec3(0.0, -0.1, 0.0);
  planner.reset(0.0, in, Foot::kLeft);
  std::FILE* fp = std::fopen(path, "wb");
  if (!fp) return 1;
  const int start = static_cast<int>(std::lround(t_start / dt));
  int written = 0, skipped = 0;
  for (int k = 1; k <= start + ticks; ++k) {
    const PlannerOutput& o = planner.output();
    in.com_pos = o.com_pos;
    in.com_vel = o.com_vel;
    in.com_acc = o.com_acc;
    in.foot_pos = o.foot_pos;
    if (k == start) in.com_vel.y() += push_dvy;
    planner.update(k * dt, in);
    if (k < start) continue;
    if (!planner.output().replanned || planner.qp_ == nullptr || planner.output().qp_iterations < 0) {
      ++skipped;
      continue;
    }
    const FootstepQp& q = *planner.qp_;
    const int n = q.n_var_, ne = q.n_eq_, ni = q.n_in_;
    if (n == 0) {
      ++skipped;
      continue;
    }
    std::vector<double> rec;
    rec.insert(rec.end(), {double(n), double(ne), double(ni), double(k)});
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) rec.push_back(q.H_(i, j));
    for (int i = 0; i < n; ++i) rec.push_back(q.f_[i]);
    for (int i = 0; i < ne; ++i)
      for (int j = 0; j < n; ++j) rec.push_back(q.A_eq_(i, j));
    for (int i = 0; i < ne; ++i) rec.push_back(q.b_eq_[i]);
    for (int i = 0; i < ni; ++i)
      for (int j = 0; j < n; ++j) rec.push_back(q.A_(i, j));
    for (int i = 0; i < ni; ++i) rec.push_back(q.l_[i]);
    for (int i = 0; i < ni; ++i) rec.push_back(q.u_[i]);
    for (int i = 0; i < n; ++i) rec.push_back(q.lb_[i]);
    for (int i = 0; i < n; ++i) rec.push_back(q.ub_[i]);
    const runsim::Vec x = q.solver_->x();
    for (int i = 0; i < n; ++i) rec.push_back(i < x.size() ? x[i] : 0.0);
    std::fwrite(rec.data(), sizeof(double), rec.size(), fp);
    ++written;
  }
  std::fclose(fp);
  std::printf("wrote %d footstep QPs to %s (%d ticks without a QP solve; planner status %d, mode %d)\n", written,
              path, skipped, static_cast<int>(planner.output().status), static_cast<int>(params.footstep_mode));
  return written > 0 ? 0 : 1;
}
#endif

/// See the file comment (--replay).
int replay(const char* path, int repeats, const char* mode, const char* only) {
  std::vector<std::string> names;
  {
    std::FILE* fn = std::fopen((std::string(path) + ".names").c_str(), "r");
    if (!fn) return 1;
    char buf[512];
    while (std::fgets(buf, sizeof buf, fn)) {
      std::string s(buf);
      while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
      names.push_back(s);
    }
    std::fclose(fn);
  }
  std::FILE* fp = std::fopen(path, "rb");
  if (!fp) return 1;
  std::fseek(fp, 0, SEEK_END);
  const long bytes = std::ftell(fp);
  std::fseek(fp, 0, SEEK_SET);
  std::vector<double> v(static_cast<size_t>(bytes) / sizeof(double));
  if (std::fread(v.data(), sizeof(double), v.size(), fp) != v.size()) return 1;
  std::fclose(fp);
  // fam -> seq -> problems
  std::vector<std::vector<std::vector<QpProblem>>> fam(names.size());
  std::vector<std::vector<std::vector<RowCopy>>> famr(names.size());
  // QP_BENCH_ROW_MAJOR=1: solve through solve_row_major, as the Python benchmark does
  const bool row_major = std::getenv("QP_BENCH_ROW_MAJOR") != nullptr;
  // QP_BENCH_EVICT=KB: write a buffer of that size before every timed solve (evicts the solver's
  // data from L1/L2 and its code from L2, as the Python benchmark's interleaved runners and
  // interpreter do; data writes leave the L1 instruction cache alone)
  const char* ev = std::getenv("QP_BENCH_EVICT");
  std::vector<double> evict_buf(ev ? static_cast<size_t>(std::atol(ev)) * 128 : 0, 0.0);
  auto evict = [&]() {
    for (size_t i = 0; i < evict_buf.size(); i += 8) evict_buf[i] += 1.0;
  };
  size_t o = 0;
  auto take = [&](Eigen::Index k) {
    Eigen::Map<const Eigen::VectorXd> m(v.data() + o, k);
    o += static_cast<size_t>(k);
    return Eigen::VectorXd(m);
  };
  while (o < v.size()) {
    const int n = int(v[o]), ne = int(v[o + 1]), ni = int(v[o + 2]), fi = int(v[o + 3]), si = int(v[o + 4]);
    o += 5;
    QpProblem p;
    p.H = Eigen::Map<const Eigen::MatrixXd>(take(n * n).data(), n, n);
    p.f = take(n);
    p.A_eq = Eigen::Map<const Eigen::Matrix<double, -1, -1, Eigen::RowMajor>>(take(ne * n).data(), ne, n);
    p.b_eq = take(ne);
    p.A = Eigen::Map<const Eigen::Matrix<double, -1, -1, Eigen::RowMajor>>(take(ni * n).data(), ni, n);
    p.l = take(ni);
    p.u = take(ni);
    p.lb = take(n);
    p.ub = take(n);
    take(n);
    if ((p.lb.array() == -INFINITY).all() && (p.ub.array() == INFINITY).all()) {
      p.lb.resize(0);
      p.ub.resize(0);
    }
    auto& seqs = fam[static_cast<size_t>(fi)];
    if (static_cast<int>(seqs.size()) <= si) seqs.resize(static_cast<size_t>(si) + 1);
    auto& seqr = famr[static_cast<size_t>(fi)];
    if (static_cast<int>(seqr.size()) <= si) seqr.resize(static_cast<size_t>(si) + 1);
    seqr[static_cast<size_t>(si)].push_back(RowCopy{p.A_eq, p.A});
    seqs[static_cast<size_t>(si)].push_back(std::move(p));
  }
  const bool do_warm = std::strcmp(mode, "cold") != 0, do_cold = std::strcmp(mode, "warm") != 0;
  std::printf("| family | warm median us (p10-p90) | cold median us (p10-p90) | iterations w/c | refinement steps mean w/c | not optimal w/c |\n|---|---|---|---|---|---|\n");
  for (size_t f = 0; f < fam.size(); ++f) {
    if (only != nullptr && names[f].find(only) == std::string::npos) continue;
    std::vector<double> tw, tc, iw, ic;
    int fw = 0, fc = 0;
    double rw = 0.0, rc = 0.0;
    for (int r = 0; r < repeats; ++r) {
      for (size_t si = 0; si < fam[f].size(); ++si) {
        const auto& seq = fam[f][si];
        const auto& seqr = famr[f][si];
        auto timed = [&](QpSolver& s, size_t t, QpStatus& st) {
          evict();
          return row_major ? time_solve_row(s, seq[t], seqr[t], st) : time_solve(s, seq[t], st);
        };
        int mn = 1, me = 0, mi = 0;
        for (const auto& p : seq) {
          mn = std::max(mn, int(p.f.size()));
          me = std::max(me, int(p.b_eq.size()));
          mi = std::max(mi, int(p.l.size()));
        }
        QpSolver warm(mn, me, mi), cold(mn, me, mi);
        for (size_t t = 0; t < seq.size(); ++t) {
          QpStatus st;
          if (do_cold) {
            cold.reset();
            const double a = timed(cold, t, st);
            if (t > 0) {
              tc.push_back(a);
              ic.push_back(cold.iterations());
              rc += cold.kkt().refinement_steps;
              fc += st != QpStatus::kOptimal;
            }
          }
          if (do_warm) {
            const double b = timed(warm, t, st);
            if (t > 0) {
              tw.push_back(b);
              iw.push_back(warm.iterations());
              rw += warm.kkt().refinement_steps;
              fw += st != QpStatus::kOptimal;
            }
          }
        }
      }
    }
    auto cell = [](const std::vector<double>& t) {
      char b[64];
      if (t.empty()) return std::string("-");
      std::snprintf(b, sizeof b, "%.2f (%.2f-%.2f)", pct(t, 0.5), pct(t, 0.1), pct(t, 0.9));
      return std::string(b);
    };
    std::printf("| %s | %s | %s | %.0f/%.0f | %.2f/%.2f | %d/%d |\n", names[f].c_str(), cell(tw).c_str(),
                cell(tc).c_str(), iw.empty() ? 0.0 : pct(iw, 0.5), ic.empty() ? 0.0 : pct(ic, 0.5),
                tw.empty() ? 0.0 : rw / tw.size(), tc.empty() ? 0.0 : rc / tc.size(), fw, fc);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 2 && std::strcmp(argv[1], "--replay") == 0)
    return replay(argv[2], argc > 3 ? std::atoi(argv[3]) : 5, argc > 4 ? argv[4] : "both",
                  argc > 5 ? argv[5] : nullptr);
  if (argc > 2 && std::strcmp(argv[1], "--dump-footstep") == 0) {
#ifdef RUNSIM_QP_BENCH_PLANNER
    return dump_footstep(argv[2], argc > 3 ? std::atof(argv[3]) : 0.0, argc > 4 ? std::atof(argv[4]) : 5.0,
                         argc > 5 ? std::atoi(argv[5]) : 300);
#else
    std::fprintf(stderr, "qp_bench: built without runsim::planner\n");
    return 2;
#endif
  }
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
