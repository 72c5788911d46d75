#pragma once
/// \file finite.hpp
/// A vectorised finiteness check of an Eigen vector or matrix, shared by the QP solver's input
/// checks and the WBC's measurement checks (both on the 1 kHz path).
#include <Eigen/Core>

namespace runsim {

/// Whether every entry is finite: x * 0 is 0 for finite x and NaN for NaN/Inf, so the sum is 0
/// exactly when all entries are finite. Summed one contiguous inner vector (column of a
/// column-major, row of a row-major matrix) at a time, which vectorises; Eigen's allFinite() or a
/// 2-D reduction over a strided Ref is a scalar loop (measured: 1.4 us of a 17 us footstep solve).
template <class M>
bool all_finite(const M& m) {
  if (m.size() == 0) return true;
  double acc = 0.0;
  if constexpr (M::IsVectorAtCompileTime) {
    acc = (m.array() * 0.0).sum();
  } else if constexpr (M::IsRowMajor) {
    for (Eigen::Index i = 0; i < m.rows(); ++i) acc += (m.row(i).array() * 0.0).sum();
  } else {
    for (Eigen::Index j = 0; j < m.cols(); ++j) acc += (m.col(j).array() * 0.0).sum();
  }
  return acc == 0.0;
}

}  // namespace runsim
