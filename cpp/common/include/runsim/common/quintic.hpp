/// \file quintic.hpp
/// The one quintic of runsim: a 5th-order polynomial p(s), s in [0, T], fixed by position,
/// velocity and acceleration at both ends. Swing-foot landing profiles, blends and re-plans are
/// all this polynomial with different boundary values.
#pragma once

#include "runsim/common/fwd.hpp"

namespace runsim {

/// p(s) = c0 + c1 s + ... + c5 s^5 with p(0) = p0, p'(0) = v0, p''(0) = a0, p(T) = p1,
/// p'(T) = v1, p''(T) = a1. Scalar (one axis); header-only, no allocation.
class Quintic {
 public:
  Quintic() = default;

  /// The quintic through the given boundary values over a duration T > 0 (the caller checks T;
  /// T <= 0 gives non-finite coefficients).
  static Quintic through(double p0, double v0, double a0, double p1, double v1, double a1, double T) {
    Quintic q;
    const double T2 = T * T, T3 = T2 * T, T4 = T3 * T, T5 = T4 * T;
    const double h = p1 - p0;
    q.c_[0] = p0;
    q.c_[1] = v0;
    q.c_[2] = 0.5 * a0;
    q.c_[3] = (20.0 * h - (8.0 * v1 + 12.0 * v0) * T - (3.0 * a0 - a1) * T2) / (2.0 * T3);
    q.c_[4] = (-30.0 * h + (14.0 * v1 + 16.0 * v0) * T + (3.0 * a0 - 2.0 * a1) * T2) / (2.0 * T4);
    q.c_[5] = (12.0 * h - 6.0 * (v1 + v0) * T + (a1 - a0) * T2) / (2.0 * T5);
    return q;
  }

  /// Position, velocity and acceleration at s (not clamped: the caller picks s in [0, T]).
  void eval(double s, double& p, double& v, double& a) const {
    const double* c = c_;
    p = c[0] + s * (c[1] + s * (c[2] + s * (c[3] + s * (c[4] + s * c[5]))));
    v = c[1] + s * (2.0 * c[2] + s * (3.0 * c[3] + s * (4.0 * c[4] + s * 5.0 * c[5])));
    a = 2.0 * c[2] + s * (6.0 * c[3] + s * (12.0 * c[4] + s * 20.0 * c[5]));
  }

  double coefficient(int i) const { return c_[i]; }

 private:
  double c_[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
};

}  // namespace runsim
