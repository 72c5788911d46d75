/// \file com_estimator.hpp
/// CoM state estimate for the planner (ours; the thesis feeds the measured CoM position and velocity
/// straight into the planner, which re-plans from them every tick).
///
/// A complementary filter per axis: each tick the last estimate is propagated over dt with the
/// acceleration the controller commanded for that tick (prediction), then pulled towards the
/// measurement with first-order time constants (correction):
///
///   v^- = v + a dt,             p^- = p + v dt + a dt^2 / 2
///   v   = v^- + k_v (v_m - v^-), p   = p^- + k_p (p_m - p^-),   k = dt / (tau + dt)
///
/// White measurement noise of std s leaves a std of about s sqrt(k / (2 - k)) (s sqrt(dt / 2 tau)
/// for tau >> dt); an error e_a of the predicted acceleration leaves a velocity bias of about
/// tau e_a. The prediction is the WBC's planned contact-force sum / m + g (the acceleration the
/// whole-body QP asks MuJoCo for) or the planner's reference acceleration. tau = 0 passes the
/// measurement through unchanged. Allocation-free; update() never throws.
#pragma once

#include <vector>

#include "runsim/common/field_info.hpp"
#include "runsim/common/fwd.hpp"

namespace runsim::control {

/// Settings of the CoM estimate (ours; defaults: off, the thesis's direct measurement).
struct ComEstimatorSettings {
  bool enabled = false;              ///< give the planner the filtered CoM state instead of the measured one
  double vel_time_constant_s = 0.01; ///< tau_v of the velocity correction, s (0: the measurement)
  double pos_time_constant_s = 0.01; ///< tau_p of the position correction, s (0: the measurement)
  bool use_wbc_forces = true;        ///< predict with the WBC's contact forces (else the planner's reference)
  /// The field table (units, ranges, docs; runsim/common/field_info.hpp): the config's source.
  static const std::vector<FieldInfo<ComEstimatorSettings>>& fields();
  /// Throws std::invalid_argument naming the offending field.
  void validate() const;
};

class ComEstimator {
 public:
  ComEstimator() = default;
  ComEstimator(const ComEstimatorSettings& settings, double dt_s);

  /// Start from a measured state (no filtering at the first tick).
  void reset(const Vec3& pos, const Vec3& vel);
  /// One tick: predict the last estimate over dt with acc_pred (m/s^2, the acceleration of the
  /// tick that just ended), then correct it towards the measurement. A non-finite acc_pred is
  /// treated as zero; a non-finite measurement leaves the prediction (the planner sees that
  /// the input was finite, not that it was bad: the caller checks the measurement).
  void update(const Vec3& pos_meas, const Vec3& vel_meas, const Vec3& acc_pred);

  const Vec3& pos() const { return pos_; }
  const Vec3& vel() const { return vel_; }
  double pos_gain() const { return k_p_; }
  double vel_gain() const { return k_v_; }
  bool started() const { return started_; }

 private:
  double dt_ = 1e-3;
  double k_p_ = 1.0, k_v_ = 1.0;
  bool started_ = false;
  Vec3 pos_ = Vec3::Zero(), vel_ = Vec3::Zero();
};

}  // namespace runsim::control
