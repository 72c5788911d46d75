/// \file qp_test_problems.hpp
/// Random QP generators for the QP tests and the C++ benchmark (test-only code).
///
/// - known_solution(): problems built from a chosen x*, multipliers and active set, so the
///   optimum is known independently of the solver (STYLE.md 6.2).
/// - footstep_like() / wbc_like(): the structure of the footstep QP (thesis eq. 4.1 with the
///   polygonal regions of errata 4.3) and of the whole-body QP (eq. 6.16); the Python benchmark
///   (python/runsim/bench_qp.py) builds the same two families with numpy.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/Dense>

#include "runsim/common/fwd.hpp"

namespace runsim::qp::testing {

/// A QP in the solver's form; empty lb/ub mean no bounds.
struct QpProblem {
  Mat H;
  Vec f;
  Mat A_eq;
  Vec b_eq;
  Mat A;
  Vec l, u, lb, ub;
  int n() const { return static_cast<int>(f.size()); }
};

/// A problem with its known solution (x, multipliers in the solver's sign convention, active set).
struct KnownProblem {
  QpProblem qp;
  Vec x, y_eq, z_in, z_box;
  Eigen::VectorXi active_in, active_box;
};

inline double inf() { return std::numeric_limits<double>::infinity(); }

/// Uniform matrix in [-1, 1].
inline Mat random_mat(int rows, int cols, std::mt19937& rng) {
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  Mat m(rows, cols);
  for (int j = 0; j < cols; ++j)
    for (int i = 0; i < rows; ++i) m(i, j) = d(rng);
  return m;
}
inline Vec random_vec(int n, std::mt19937& rng) { return random_mat(n, 1, rng); }

/// SPD matrix Q diag(lambda) Q' with eigenvalues log-spaced in [1, cond].
inline Mat random_spd(int n, double cond, std::mt19937& rng) {
  const Mat q = Eigen::HouseholderQR<Mat>(random_mat(n, n, rng)).householderQ();
  Vec lam(n);
  for (int i = 0; i < n; ++i) lam[i] = std::pow(cond, n > 1 ? double(i) / (n - 1) : 0.0);
  Mat H = q * lam.asDiagonal() * q.transpose();
  return 0.5 * (H + H.transpose());
}

/// Random QP whose optimum is known by construction: x* random, n_act_in of the n_in rows and
/// n_act_box of the n bounds active at x* with multipliers |z| in [0.1, 1] (strict
/// complementarity), the others inactive by a slack in [0.1, 1]; f = -(H x* + A_eq'y + A'z + z_box).
/// Two-sided rows and rows with one infinite side are mixed in; requires
/// n_eq + n_act_in + n_act_box <= n (independent active rows with probability 1).
inline KnownProblem known_solution(int n, int n_eq, int n_in, int n_act_in, int n_act_box,
                                   bool box, double cond, std::mt19937& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  KnownProblem k;
  QpProblem& p = k.qp;
  p.H = random_spd(n, cond, rng);
  k.x = random_vec(n, rng);
  p.A_eq = random_mat(n_eq, n, rng);
  p.b_eq = p.A_eq * k.x;
  k.y_eq = random_vec(n_eq, rng);
  p.A = random_mat(n_in, n, rng);
  const Vec ax = p.A * k.x;
  p.l.resize(n_in);
  p.u.resize(n_in);
  k.z_in = Vec::Zero(n_in);
  k.active_in = Eigen::VectorXi::Zero(n_in);
  // which rows are active: a random subset of size n_act_in
  std::vector<int> idx(n_in);
  for (int i = 0; i < n_in; ++i) idx[i] = i;
  std::shuffle(idx.begin(), idx.end(), rng);
  for (int m = 0; m < n_in; ++m) {
    const int i = idx[m];
    const double gap = 0.1 + 0.9 * unit(rng);
    const int kind = static_cast<int>(unit(rng) * 3.0);  // 0 two-sided, 1 lower only, 2 upper only
    if (m < n_act_in) {
      const bool upper = kind == 2 || (kind == 0 && unit(rng) < 0.5);
      const double zmag = 0.1 + 0.9 * unit(rng);
      if (upper) {
        p.u[i] = ax[i];
        p.l[i] = kind == 0 ? ax[i] - gap : -inf();
        k.z_in[i] = zmag;
        k.active_in[i] = 1;
      } else {
        p.l[i] = ax[i];
        p.u[i] = kind == 0 ? ax[i] + gap : inf();
        k.z_in[i] = -zmag;
        k.active_in[i] = -1;
      }
    } else {
      const double gap2 = 0.1 + 0.9 * unit(rng);
      p.l[i] = kind == 2 ? -inf() : ax[i] - gap;
      p.u[i] = kind == 1 ? inf() : ax[i] + gap2;
    }
  }
  k.z_box = Vec::Zero(n);
  k.active_box = Eigen::VectorXi::Zero(n);
  if (box) {
    p.lb.resize(n);
    p.ub.resize(n);
    std::vector<int> jdx(n);
    for (int j = 0; j < n; ++j) jdx[j] = j;
    std::shuffle(jdx.begin(), jdx.end(), rng);
    for (int m = 0; m < n; ++m) {
      const int j = jdx[m];
      const double gap = 0.1 + 0.9 * unit(rng);
      if (m < n_act_box) {
        const double zmag = 0.1 + 0.9 * unit(rng);
        if (unit(rng) < 0.5) {
          p.ub[j] = k.x[j];
          p.lb[j] = k.x[j] - gap;
          k.z_box[j] = zmag;
          k.active_box[j] = 1;
        } else {
          p.lb[j] = k.x[j];
          p.ub[j] = unit(rng) < 0.5 ? k.x[j] + gap : inf();
          k.z_box[j] = -zmag;
          k.active_box[j] = -1;
        }
      } else {
        p.lb[j] = unit(rng) < 0.2 ? -inf() : k.x[j] - gap;
        p.ub[j] = k.x[j] + 0.1 + 0.9 * unit(rng);
      }
    }
  }
  p.f = -(p.H * k.x + p.A_eq.transpose() * k.y_eq + p.A.transpose() * k.z_in + k.z_box);
  return k;
}

/// Footstep-QP-like problem (thesis 4.1-4.3 with errata): n_steps footsteps (x, y), their
/// take-off states S_TO (4 per step) tied to the footsteps by 4 n_steps equality rows
/// S_TO = M chi_ft + s0 (M dense, block-diagonal per axis, as D_R D_delta of eq. 3.26), and per
/// footstep a 16-edge polygon inscribed in the step ellipse around the previous footstep plus the
/// half-plane k dy >= W_min (17 rows each). Cost: 1e4 on footsteps (first pair 1e-2: stance),
/// 1e3 on the final take-off velocities, 1e-2 elsewhere (regularisation).
/// n_steps = 5 gives n = 30, n_eq = 20, n_in = 85. phase in [0, 1) varies the data slowly.
inline QpProblem footstep_like(int n_steps, double phase, std::mt19937& rng, double desired_noise) {
  const int nf = 2 * n_steps;
  const int n = 6 * n_steps;
  const int n_eq = 4 * n_steps;
  const int edges = 16;
  const int n_in = n_steps * (edges + 1);
  std::normal_distribution<double> noise(0.0, 1.0);
  QpProblem p;
  // cost
  Vec w = Vec::Constant(n, 1e-2);
  for (int i = 0; i < nf; ++i) w[i] = 1e4;
  w[0] = 1e-2;
  w[n_steps] = 1e-2;
  w[nf + 2 * n_steps - 1] = 1e3;      // xdot_TO,n
  w[nf + 4 * n_steps - 1] = 1e3;      // ydot_TO,n
  p.H = w.asDiagonal();
  // desired footsteps: a grid (0.3 m steps, alternating y = +0.10 / -0.15) plus noise
  Vec xd = Vec::Zero(n);
  for (int i = 0; i < n_steps; ++i) {
    xd[i] = 0.3 * (i + 1) + 0.02 * std::sin(2.0 * M_PI * phase) + desired_noise * noise(rng);
    xd[n_steps + i] = ((i % 2) == 0 ? -0.15 : 0.10) + desired_noise * noise(rng);
  }
  xd[nf + 2 * n_steps - 1] = 1.5;
  xd[nf + 4 * n_steps - 1] = 0.0;
  p.f = -(w.asDiagonal() * xd);
  // equalities: [-M | I] eps = s0, M per axis 2 n_steps x n_steps
  p.A_eq = Mat::Zero(n_eq, n);
  p.b_eq = Vec::Zero(n_eq);
  for (int axis = 0; axis < 2; ++axis) {
    for (int r = 0; r < 2 * n_steps; ++r) {
      const int row = axis * 2 * n_steps + r;
      for (int c = 0; c < n_steps; ++c)
        p.A_eq(row, axis * n_steps + c) =
            -(std::exp(-0.5 * std::abs(r / 2 - c)) * (r % 2 ? 2.0 : 0.5) +
              0.05 * std::sin(2.0 * M_PI * phase + r + 3 * c));
      p.A_eq(row, nf + row) = 1.0;
      p.b_eq[row] = 0.1 * std::cos(r + 2.0 * M_PI * phase);
    }
  }
  // footstep regions: polygon of the ellipse around the previous footstep (the first around the
  // fixed stance foot at (0, 0.10)), centre shifted by k W_min laterally
  const double l_max = 0.45, w_min = 0.10, w_max = 0.40;
  p.A = Mat::Zero(n_in, n);
  p.l = Vec::Constant(n_in, -inf());
  p.u = Vec::Zero(n_in);
  int row = 0;
  for (int i = 0; i < n_steps; ++i) {
    const double k = (i % 2) == 0 ? -1.0 : 1.0;  // previous foot left (i even) -> step to -y
    const double a = l_max, b = w_max - w_min;
    for (int e = 0; e < edges; ++e) {
      const double t0 = 2.0 * M_PI * e / edges, t1 = 2.0 * M_PI * (e + 1) / edges;
      // outward normal of the chord between ellipse points t0 and t1
      const double px0 = a * std::cos(t0), py0 = b * std::sin(t0);
      const double px1 = a * std::cos(t1), py1 = b * std::sin(t1);
      const double nx = py1 - py0, ny = -(px1 - px0);
      const double off = nx * px0 + ny * py0;  // n' (chi - c) <= off
      // chi_i - chi_{i-1} - (0, k w_min) inside
      p.A(row, i) = nx;
      p.A(row, n_steps + i) = ny;
      double rhs = off + ny * k * w_min;
      if (i > 0) {
        p.A(row, i - 1) = -nx;
        p.A(row, n_steps + i - 1) = -ny;
      } else {
        rhs += ny * 0.10;
      }
      p.u[row] = rhs;
      ++row;
    }
    // half-plane k (y_i - y_{i-1}) >= w_min  <=>  -k y_i + k y_{i-1} <= -w_min
    p.A(row, n_steps + i) = -k;
    double rhs = -w_min;
    if (i > 0) p.A(row, n_steps + i - 1) = k;
    else rhs += -k * 0.10;
    p.u[row] = rhs;
    ++row;
  }
  return p;
}

/// WBC-QP-like problem (thesis eq. 6.16): u = [tau (n - 24); f_c (8 contact points x 3)], cost
/// 1/2 sum ||D u - d||^2 over 40 dense task rows plus 1e-3 ||u||^2, torque box bounds
/// +-tau_max, normal-force bounds 0 <= f_z <= f_max (16 bounds), friction pyramid
/// |f_x|, |f_y| <= mu f_z as 32 one-sided rows. phase in [0, 1) varies D and d slowly.
inline QpProblem wbc_like(int n, double phase, const Mat& D0, const Mat& D1, const Vec& ud,
                          std::mt19937& rng) {
  const int n_c = 8;
  const int n_tau = n - 3 * n_c;
  const double mu = 0.7, tau_max = 150.0, f_max = 1000.0;
  QpProblem p;
  const Mat D = D0 + 0.05 * std::sin(2.0 * M_PI * phase) * D1;
  // task targets: the desired input with forces pushed slightly outside some cones
  Vec u_des = ud;
  for (int c = 0; c < n_c; ++c) u_des[n_tau + 3 * c] += 20.0 * std::sin(2.0 * M_PI * phase + c);
  const Vec d = D * u_des;
  // scale rows so the force part (~100 N) and torque part (~50 Nm) weigh alike
  p.H = D.transpose() * D + 1e-3 * Mat::Identity(n, n);
  p.f = -D.transpose() * d;
  p.A_eq.resize(0, n);
  p.b_eq.resize(0);
  p.A = Mat::Zero(4 * n_c, n);
  p.l = Vec::Constant(4 * n_c, -inf());
  p.u = Vec::Zero(4 * n_c);
  for (int c = 0; c < n_c; ++c) {
    const int fx = n_tau + 3 * c, fy = fx + 1, fz = fx + 2;
    for (int s = 0; s < 2; ++s) {
      const double sg = s == 0 ? 1.0 : -1.0;
      p.A(4 * c + 2 * s, fx) = sg;
      p.A(4 * c + 2 * s, fz) = -mu;
      p.A(4 * c + 2 * s + 1, fy) = sg;
      p.A(4 * c + 2 * s + 1, fz) = -mu;
    }
  }
  p.lb = Vec::Constant(n, -inf());
  p.ub = Vec::Constant(n, inf());
  for (int j = 0; j < n_tau; ++j) {
    p.lb[j] = -tau_max;
    p.ub[j] = tau_max;
  }
  for (int c = 0; c < n_c; ++c) {
    p.lb[n_tau + 3 * c + 2] = 0.0;
    p.ub[n_tau + 3 * c + 2] = f_max;
  }
  (void)rng;
  return p;
}

/// Fixed data of one WBC-like sequence: task matrix D0 (40 x n) with a column scaling that
/// makes forces ~100 N and torques ~50 Nm balanced, a variation D1 and a desired input.
struct WbcSeed {
  Mat D0, D1;
  Vec ud;
};
inline WbcSeed wbc_seed(int n, std::mt19937& rng) {
  const int n_c = 8, n_tau = n - 3 * n_c;
  WbcSeed s;
  s.D0 = random_mat(40, n, rng);
  s.D1 = random_mat(40, n, rng);
  for (int j = 0; j < n; ++j) {
    const double scale = j < n_tau ? 1.0 / 50.0 : 1.0 / 100.0;
    s.D0.col(j) *= scale;
    s.D1.col(j) *= scale;
  }
  s.ud = Vec::Zero(n);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int j = 0; j < n_tau; ++j) s.ud[j] = 60.0 * unit(rng);
  for (int c = 0; c < n_c; ++c) {
    s.ud[n_tau + 3 * c] = 40.0 * unit(rng);
    s.ud[n_tau + 3 * c + 1] = 30.0 * unit(rng);
    s.ud[n_tau + 3 * c + 2] = c < 4 ? 60.0 + 60.0 * unit(rng) : -20.0 + 40.0 * unit(rng);
  }
  return s;
}

}  // namespace runsim::qp::testing

namespace runsim::qp::testing {

/// An ill-conditioned problem with a known optimum: known_solution() with n_in rows of which
/// n_act_in are active (and, with box, n_act_box active bounds), its Hessian replaced by one
/// with eigenvalues log-spaced in [1/cond, 1] (low = true: the case in which x0 = -H^-1 f is
/// ~cond times larger than x*, so GI's x = x0 + J1 w cancels) or [1, cond] (low = false),
/// dense (random orthogonal eigenvectors) or diagonal (eigenvalues in random order), and f
/// rebuilt so that the KKT conditions hold at x*.
inline KnownProblem ill_conditioned(int n, int n_in, int n_act_in, bool box, int n_act_box,
                                    double cond, bool diagonal, bool low, std::mt19937& rng) {
  KnownProblem k = known_solution(n, 0, n_in, n_act_in, n_act_box, box, 1.0, rng);
  Vec lam(n);
  for (int i = 0; i < n; ++i) lam[i] = std::pow(cond, n > 1 ? double(i) / (n - 1) : 0.0);
  if (low) lam /= cond;
  if (diagonal) {
    std::vector<int> perm(n);
    for (int i = 0; i < n; ++i) perm[i] = i;
    std::shuffle(perm.begin(), perm.end(), rng);
    k.qp.H = Mat::Zero(n, n);
    for (int i = 0; i < n; ++i) k.qp.H(i, i) = lam[perm[i]];
  } else {
    const Mat q = Eigen::HouseholderQR<Mat>(random_mat(n, n, rng)).householderQ();
    const Mat H = q * lam.asDiagonal() * q.transpose();
    k.qp.H = 0.5 * (H + H.transpose());
  }
  Vec g = k.qp.H * k.x + k.qp.A.transpose() * k.z_in;
  if (box) g += k.z_box;
  k.qp.f = -g;
  return k;
}

/// The exact optimum of the stored problem (as rounded to double, which moves it from the
/// chosen x* by up to ~cond * eps), for the active set known by construction: the KKT system
///   [H N'; N 0] [x; -z] = [-f; c]
/// solved by LU in double with 8 steps of iterative refinement whose residuals are computed
/// exactly rounded in double-double arithmetic (Ogita-Rump-Oishi Dot2: TwoProd by fma,
/// TwoSum), so x is accurate to ~eps |x| whenever cond(K) eps < 1, independent of how the QP
/// solver accumulates (no active-set search, another factorisation). Returns x; *valid
/// (if given) says whether that point is the optimum of the stored problem: feasible within
/// 1e-9 and its multipliers of the known signs (near cond ~1e14 the rounding of f can move
/// the optimum by ~0.1, across the 0.1 slacks of the construction, to another active set).
inline Vec exact_optimum(const KnownProblem& k, bool* valid = nullptr) {
  const QpProblem& p = k.qp;
  const int n = p.n();
  std::vector<std::pair<Vec, double>> rows;  // active normals a and right-hand sides
  for (int i = 0; i < p.A.rows(); ++i)
    if (k.active_in[i] != 0) rows.emplace_back(p.A.row(i).transpose(), k.active_in[i] > 0 ? p.u[i] : p.l[i]);
  for (int j = 0; j < p.lb.size(); ++j)
    if (k.active_box[j] != 0) rows.emplace_back(Vec::Unit(n, j), k.active_box[j] > 0 ? p.ub[j] : p.lb[j]);
  const int m = static_cast<int>(rows.size());
  Mat K = Mat::Zero(n + m, n + m);
  K.topLeftCorner(n, n) = p.H;
  Vec rhs(n + m);
  rhs.head(n) = -p.f;
  for (int r = 0; r < m; ++r) {
    K.block(n + r, 0, 1, n) = rows[r].first.transpose();
    K.block(0, n + r, n, 1) = rows[r].first;
    rhs[n + r] = rows[r].second;
  }
  const Eigen::PartialPivLU<Mat> lu(K);
  Vec s = lu.solve(rhs);
  for (int it = 0; it < 8; ++it) {
    Vec res(n + m);
    for (int i = 0; i < n + m; ++i) {
      double hi = rhs[i], lo = 0.0;
      for (int j = 0; j < n + m; ++j) {
        const double prod = -K(i, j) * s[j];
        const double perr = std::fma(-K(i, j), s[j], -prod);
        const double sum = hi + prod;
        const double bb = sum - hi;
        const double serr = (hi - (sum - bb)) + (prod - bb);
        hi = sum;
        lo += perr + serr;
      }
      res[i] = hi + lo;
    }
    s += lu.solve(res);
  }
  if (valid) {
    *valid = true;
    const Vec x = s.head(n);
    const Vec ax = p.A * x;
    for (int i = 0; i < p.A.rows(); ++i)
      if (k.active_in[i] == 0 && (ax[i] < p.l[i] - 1e-9 || ax[i] > p.u[i] + 1e-9)) *valid = false;
    for (int j = 0; j < p.lb.size(); ++j)
      if (k.active_box[j] == 0 && (x[j] < p.lb[j] - 1e-9 || x[j] > p.ub[j] + 1e-9)) *valid = false;
    int r = 0;
    for (int i = 0; i < p.A.rows(); ++i)
      if (k.active_in[i] != 0 && k.active_in[i] * s[n + r++] <= 0.0) *valid = false;
    for (int j = 0; j < p.lb.size(); ++j)
      if (k.active_box[j] != 0 && k.active_box[j] * s[n + r++] <= 0.0) *valid = false;
  }
  return s.head(n);
}

}  // namespace runsim::qp::testing
