#include "runsim/control/balance_controller.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

namespace runsim::control {

namespace {
constexpr wbc::Foot kFeet[2] = {wbc::Foot::kLeft, wbc::Foot::kRight};

/// A rest-to-rest quintic over [0, T] evaluated at s clamped to it: at and after T exactly the
/// end point at rest (no round-off velocity), before 0 the start at rest.
void eval_clamped(const Quintic& q, double T, double s, double& p, double& v, double& a) {
  if (s >= T) {
    q.eval(T, p, v, a);
    v = a = 0.0;
    return;
  }
  q.eval(std::max(s, 0.0), p, v, a);
  if (s <= 0.0) v = a = 0.0;
}
}  // namespace

const std::vector<FieldInfo<BalanceSettings>>& BalanceSettings::fields() {
  static const std::vector<FieldInfo<BalanceSettings>> table = [] {
    FieldTable<BalanceSettings> t;
    RUNSIM_FIELD(t, kp_com, "1/s^2", "CoM PD stiffness per axis (our choice)").min(0.0);
    RUNSIM_FIELD(t, kd_com, "1/s", "CoM PD damping per axis (our choice)").min(0.0);
    RUNSIM_FIELD(t, shift_time_s, "s", "swing: time to move the CoM over the left foot (quintic)").gt(0.0);
    RUNSIM_FIELD(t, settle_time_s, "s", "swing: hold before lift-off").min(0.0);
    RUNSIM_FIELD(t, swing_time_s, "s", "swing: swing duration T_ft").gt(0.0);
    RUNSIM_FIELD(t, step_m, "m", "swing: target minus start of the swing foot");
    RUNSIM_FIELD(t, apex_m, "m", "swing: apex height above the start (errata 3.32: 0.10 default there)")
        .gt(0.0).max(0.3);
    RUNSIM_FIELD(t, com_margin_m, "m", "swing: lateral CoM offset from the stance foot centre");
    return t.take();
  }();
  return table;
}

void BalanceSettings::validate() const {
  validate_fields(*this, fields(), "BalanceSettings");
  if (mode != BalanceMode::kStand && mode != BalanceMode::kSwing)
    throw std::invalid_argument("BalanceSettings.mode: must be stand or swing");
}

BalanceController::BalanceController(const wbc::WbcModel& model, const wbc::WbcSettings& wbc,
                                     const BalanceSettings& settings)
    : settings_(settings), dt_(wbc.dt), wbc_(model, wbc) {
  settings_.validate();
  if (settings_.mode == BalanceMode::kSwing) {
    const double t_lift = settings_.shift_time_s + settings_.settle_time_s;
    lift_k_ = static_cast<int>(std::lround(t_lift / dt_));
    td_k_ = static_cast<int>(std::lround((t_lift + settings_.swing_time_s) / dt_));
    if (td_k_ <= lift_k_) throw std::invalid_argument("BalanceSettings.swing_time_s: shorter than one tick");
  }
  ref_.gait = GaitKind::kStanding;
  cmd_.tau = Vec::Zero(static_cast<Eigen::Index>(model.actuated_dofs.size()));
}

void BalanceController::start(const Measurement& meas) {
  for (int f = 0; f < 2; ++f) {
    const Vec3 p = meas.foot_pos.row(f).transpose();
    const Mat3 R = meas.foot_rot.middleRows<3>(3 * f);
    wbc_.set_foot_reference(kFeet[f], p, Vec3::Zero(), Vec3::Zero(), R, 0.0);
    wbc_.set_foot_mode(kFeet[f], wbc::FootMode::kStance, true);
    stance_[static_cast<std::size_t>(f)] = true;
    ref_.foot_pos[static_cast<std::size_t>(f)] = p;
    ref_.foot_vel[static_cast<std::size_t>(f)].setZero();
    ref_.foot_acc[static_cast<std::size_t>(f)].setZero();
    ref_.foot_contact[static_cast<std::size_t>(f)] = true;
  }
  wbc_.set_torso_reference(Mat3::Identity(), Vec3::Zero(), Vec3::Zero());
  com_start_ = meas.com_pos;
  com_start_.head<2>() = 0.5 * (meas.foot_pos.row(0).head<2>() + meas.foot_pos.row(1).head<2>()).transpose();
  com_goal_ = com_start_;
  com_goal_.head<2>() = meas.foot_pos.row(0).head<2>().transpose() + Vec2(0.0, -settings_.com_margin_m);
  const BalanceSettings& s = settings_;
  for (int j = 0; j < 3; ++j)
    com_shift_[static_cast<std::size_t>(j)] =
        Quintic::through(com_start_[j], 0.0, 0.0, com_goal_[j], 0.0, 0.0, s.shift_time_s);
  swing_start_ = meas.foot_pos.row(1).transpose();
  swing_goal_ = swing_start_ + s.step_m;
  apex_ = 0.5 * (swing_start_ + swing_goal_);
  apex_.z() = std::max(swing_start_.z(), swing_goal_.z()) + s.apex_m;
  rot_right_ = meas.foot_rot.middleRows<3>(3);
  for (int j = 0; j < 2; ++j)
    swing_xy_[static_cast<std::size_t>(j)] =
        Quintic::through(swing_start_[j], 0.0, 0.0, swing_goal_[j], 0.0, 0.0, s.swing_time_s);
  const double half = 0.5 * s.swing_time_s;
  swing_up_ = Quintic::through(swing_start_.z(), 0.0, 0.0, apex_.z(), 0.0, 0.0, half);
  swing_down_ = Quintic::through(apex_.z(), 0.0, 0.0, swing_goal_.z(), 0.0, 0.0, half);
  ref_.com_pos = com_start_;
  ref_.com_vel.setZero();
  ref_.com_acc.setZero();
  ref_.support = true;
  ref_.stance_foot = 0;
  ref_.phase_count = 0;
}

const Command& BalanceController::step(const Measurement& meas) {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point t0 = Clock::now();
  const int k = k_;
  const double t = k * dt_;
  if (k == 0) start(meas);
  const BalanceSettings& s = settings_;
  const bool swing = s.mode == BalanceMode::kSwing;
  // the CoM reference: fixed (stand) or the shift over the left foot (swing)
  Vec3 a_ff = Vec3::Zero();
  if (swing) {
    for (int j = 0; j < 3; ++j)
      eval_clamped(com_shift_[static_cast<std::size_t>(j)], s.shift_time_s, t, ref_.com_pos[j], ref_.com_vel[j],
                   a_ff[j]);
  }
  ref_.com_acc = a_ff + s.kp_com.cwiseProduct(ref_.com_pos - meas.com_pos) +
                 s.kd_com.cwiseProduct(ref_.com_vel - meas.com_vel);
  ref_.leg_force = wbc_.model().mass * (ref_.com_acc + Vec3(0.0, 0.0, kGravity));
  wbc_.set_com_acceleration(ref_.com_acc);
  wbc_.set_com_position(meas.com_pos);  // the yaw-momentum task's moment arms (off unless w_yaw_momentum > 0)
  if (swing) {
    constexpr std::size_t r = 1;
    if (k == lift_k_) {
      wbc_.set_foot_mode(wbc::Foot::kRight, wbc::FootMode::kSwing);
      stance_[r] = false;
      ref_.foot_contact[r] = false;
      ref_.stance_foot = 0;
      ref_.phase_count = 1;
    }
    if (k == td_k_) {
      wbc_.set_foot_mode(wbc::Foot::kRight, wbc::FootMode::kStance);
      stance_[r] = true;
      ref_.foot_contact[r] = true;
      ref_.phase_count = 2;
    }
    if (k >= lift_k_) {
      const double ts = t - (s.shift_time_s + s.settle_time_s);
      Vec3& p = ref_.foot_pos[r];
      Vec3& v = ref_.foot_vel[r];
      Vec3& a = ref_.foot_acc[r];
      eval_clamped(swing_xy_[0], s.swing_time_s, ts, p.x(), v.x(), a.x());
      eval_clamped(swing_xy_[1], s.swing_time_s, ts, p.y(), v.y(), a.y());
      const double half = 0.5 * s.swing_time_s;
      if (ts < half) eval_clamped(swing_up_, half, ts, p.z(), v.z(), a.z());
      else eval_clamped(swing_down_, half, ts - half, p.z(), v.z(), a.z());
      wbc_.set_foot_reference(wbc::Foot::kRight, p, v, a, rot_right_, std::min(ts / s.swing_time_s, 1.0));
    }
  }
  ref_.phase_time_s = t - (k >= td_k_ && td_k_ >= 0   ? td_k_ * dt_
                           : k >= lift_k_ && lift_k_ >= 0 ? lift_k_ * dt_
                                                          : 0.0);
  cmd_.wbc_status = wbc_.update(meas.M, meas.h, meas.qvel, meas.J_feet, meas.dJqd_feet, meas.foot_pos,
                                meas.foot_rot, meas.J_torso, meas.dJqd_torso, meas.torso_rot, meas.J_link,
                                meas.dJqd_link);
  cmd_.tau = wbc_.tau();
  cmd_.planner_status = planner::PlannerStatus::kOk;
  ++k_;
  wbc_ns_ += std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - t0).count();
  return cmd_;
}

}  // namespace runsim::control
