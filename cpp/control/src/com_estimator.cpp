#include "runsim/control/com_estimator.hpp"

#include <stdexcept>

namespace runsim::control {

const std::vector<FieldInfo<ComEstimatorSettings>>& ComEstimatorSettings::fields() {
  static const std::vector<FieldInfo<ComEstimatorSettings>> table = [] {
    FieldTable<ComEstimatorSettings> t;
    RUNSIM_FIELD(t, enabled, "",
                 "give the planner a filtered CoM position and velocity instead of the measured ones (ours; "
                 "cpp/control/com_estimator.hpp)");
    RUNSIM_FIELD(t, vel_time_constant_s, "s",
                 "time constant of the velocity correction towards the measurement (0: the measurement)")
        .range(0.0, 1.0);
    RUNSIM_FIELD(t, pos_time_constant_s, "s",
                 "time constant of the position correction towards the measurement (0: the measurement)")
        .range(0.0, 1.0);
    RUNSIM_FIELD(t, use_wbc_forces, "",
                 "predict with the WBC's planned contact forces / m + g (else the planner's reference acceleration)");
    return t.take();
  }();
  return table;
}

void ComEstimatorSettings::validate() const { validate_fields(*this, fields(), "ComEstimatorSettings"); }

ComEstimator::ComEstimator(const ComEstimatorSettings& s, double dt_s) : dt_(dt_s) {
  s.validate();
  if (!(dt_s > 0.0)) throw std::invalid_argument("ComEstimator: dt must be > 0");
  k_v_ = dt_s / (s.vel_time_constant_s + dt_s);
  k_p_ = dt_s / (s.pos_time_constant_s + dt_s);
}

void ComEstimator::reset(const Vec3& pos, const Vec3& vel) {
  pos_ = pos;
  vel_ = vel;
  started_ = true;
}

void ComEstimator::update(const Vec3& pos_meas, const Vec3& vel_meas, const Vec3& acc_pred) {
  if (!started_) {
    reset(pos_meas, vel_meas);
    return;
  }
  const Vec3 a = acc_pred.allFinite() ? acc_pred : Vec3::Zero();
  pos_ += vel_ * dt_ + 0.5 * dt_ * dt_ * a;
  vel_ += dt_ * a;
  if (pos_meas.allFinite()) pos_ += k_p_ * (pos_meas - pos_);
  if (vel_meas.allFinite()) vel_ += k_v_ * (vel_meas - vel_);
}

}  // namespace runsim::control
