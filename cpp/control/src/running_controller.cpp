#include "runsim/control/running_controller.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

namespace runsim::control {

namespace {
constexpr wbc::Foot kFeet[2] = {wbc::Foot::kLeft, wbc::Foot::kRight};
}

Measurement::Measurement(int nv_, int n_links_)
    : nv(nv_), n_links(n_links_), M(RowMat::Zero(nv_, nv_)), h(Vec::Zero(nv_)), qvel(Vec::Zero(nv_)),
      J_feet(RowMat::Zero(12, nv_)), dJqd_feet(Vec::Zero(12)), J_torso(RowMat::Zero(3, nv_)),
      J_link(RowMat::Zero(3 * n_links_, nv_)), dJqd_link(Vec::Zero(3 * n_links_)) {}

const std::vector<FieldInfo<PlannerSwitchSettings>>& PlannerSwitchSettings::fields() {
  static const std::vector<FieldInfo<PlannerSwitchSettings>> table = [] {
    FieldTable<PlannerSwitchSettings> t;
    RUNSIM_FIELD(t, enabled, "", "replace the planner once, at a left touch-down (thesis 7.2 switches controllers there)");
    RUNSIM_FIELD(t, after_s, "s", "switch at the first left touch-down (planner clock) at or after this time").min(0.0);
    RUNSIM_FIELD(t, cop_adaptation, "", "cop_adaptation of the planner after the switch");
    return t.take();
  }();
  return table;
}

void PlannerSwitchSettings::validate() const { validate_fields(*this, fields(), "PlannerSwitchSettings"); }

const std::vector<FieldInfo<PushGateSettings>>& PushGateSettings::fields() {
  static const std::vector<FieldInfo<PushGateSettings>> table = [] {
    FieldTable<PushGateSettings> t;
    RUNSIM_FIELD(t, lateral_dv_min_mps, "m/s",
                 "the WBC's torso push gains (wbc.kp/kd_torso_push) act only after a measured sideways push: the "
                 "change of the planner's lateral CoM velocity over window_s that the WBC's planned contact forces "
                 "do not explain is at least this (ours, issue 12; 0: no measured push asked for, the gate is then "
                 "lateral_share_min's alone)")
        .range(0.0, 10.0);
    RUNSIM_FIELD(t, window_s, "s", "window of the measured lateral push (whole ticks)").range(0.001, 2.0);
    RUNSIM_FIELD(t, hold_s, "s",
                 "a measured lateral push opens the gate for this long after it (the lateral recovery may switch "
                 "on later)")
        .range(0.0, 10.0);
    RUNSIM_FIELD(t, lateral_share_min, "",
                 "and the planner's lateral recovery switched on by a plan whose lateral share of the footstep cost "
                 "is at least this (forward / backward pushes that switch it on give ~0, sideways ones ~1; 0: the "
                 "measured push alone, which admits diagonal pushes)")
        .range(0.0, 1.0);
    return t.take();
  }();
  return table;
}

void PushGateSettings::validate() const { validate_fields(*this, fields(), "PushGateSettings"); }

void ControllerSettings::validate() const {
  contact.validate();
  swing.validate();
  planner_switch.validate();
  schedule.validate();
  walking.validate();
  com_estimator.validate();
  friction_observer.validate();
  push_gate.validate();
}

RunningController::RunningController(const wbc::WbcModel& model, const planner::PlannerParams& planner,
                                     const wbc::WbcSettings& wbc, const ControllerSettings& settings)
    : settings_(settings), dt_(planner.dt_s), t_stance_(planner.stance_time_s),
      t_flight_(planner.flight_time_s), gravity_(planner.gravity), wbc_(model, wbc) {
  settings_.validate();
  com_est_ = ComEstimator(settings_.com_estimator, dt_);
  friction_ = FrictionObserver(settings_.friction_observer, dt_, wbc.mu);
  {
    const int n = std::max(1, static_cast<int>(std::lround(settings_.push_gate.window_s / dt_)));
    lat_v_.assign(static_cast<std::size_t>(n) + 1, 0.0);
    lat_c_.assign(static_cast<std::size_t>(n) + 1, 0.0);
  }
  if (std::abs(wbc.dt - planner.dt_s) > 1e-12)
    throw std::invalid_argument("RunningController: WbcSettings.dt must equal PlannerParams.dt_s");
  planner::PlannerParams p1 = planner;
  if (!settings_.schedule.empty())  // the schedule's first gait decides single or double stance
    p1.gait = settings_.schedule.first_gait() == GaitKind::kHopping ? planner::Gait::kHopping
                                                                     : planner::Gait::kRunning;
  hopping_ = p1.gait == planner::Gait::kHopping;
  initial_gait_ = hopping_ ? GaitKind::kHopping : settings_.schedule.first_gait();
  active_ = initial_gait_;
  planner_ = std::make_unique<planner::RunningPlanner>(p1);
  if (settings_.schedule.needs_walking()) {
    planner::WalkingParams w = settings_.walking;
    // one rate limit for the command of every gait: the walking planner's ramp is the schedule's
    if (settings_.schedule.acc_mps2 > 0.0) w.acc_max_mps2 = settings_.schedule.acc_mps2;
    if (std::abs(w.dt_s - dt_) > 1e-12)
      throw std::invalid_argument("RunningController: WalkingParams.dt_s must equal PlannerParams.dt_s");
    walker_ = std::make_unique<planner::WalkingPlanner>(w);
  }
  if (settings_.planner_switch.enabled) {
    planner::PlannerParams p2 = p1;
    p2.cop_adaptation = settings_.planner_switch.cop_adaptation;
    next_planner_ = std::make_unique<planner::RunningPlanner>(p2);
  }
  const double z_land = planner.z_floor_m + planner.foot_height_m;
  const double z_apex = z_land + planner.swing_apex_height_m;
  for (int f = 0; f < 2; ++f) {
    sw_[f] = ContactSwitch(settings_.contact, dt_);
    swing_[f] = SwingReference(settings_.swing, f, dt_, z_land, z_apex);
  }
  cmd_.tau = Vec::Zero(static_cast<Eigen::Index>(model.actuated_dofs.size()));
}

RunningController::~RunningController() = default;

void RunningController::reset() {
  if (!std::isnan(switched_at_s_)) {  // back to the first planner (kept since the switch)
    planner_.swap(next_planner_);
    switched_at_s_ = std::numeric_limits<double>::quiet_NaN();
  }
  for (int f = 0; f < 2; ++f) {
    sw_[f] = ContactSwitch(settings_.contact, dt_);
    ref_pos_[f].setZero();
    ref_vel_[f].setZero();
    ref_acc_[f].setZero();
  }
  k_ = 0;
  seg_ = -1;
  fresh_reset_ = false;
  push_state_ = false;
  lateral_recovery_prev_ = false;
  lateral_share_ok_ = false;
  lat_n_ = 0;
  lat_head_ = 0;
  lat_dv_ = 0.0;
  lat_measured_until_ = -std::numeric_limits<double>::infinity();
  active_ = initial_gait_;
  acc_fb_.setZero();
  acc_pred_.setZero();
  v_cmd_.setZero();
  ref_ = GaitReference();
  gait_switched_at_s_ = std::numeric_limits<double>::quiet_NaN();
  planned_prev_ = {true, true};
  wbc_.reset();
  friction_.reset();
  wbc_.set_friction_coefficient(friction_.mu(), settings_.friction_observer.drive_low_friction_switch);
}

void RunningController::observe_friction(double t, const Measurement& meas) {
  // the forces the WBC planned for the tick that just ended, at the contact scales they were planned with
  if (k_ == 0 || cmd_.wbc_status != wbc::WbcStatus::kOk) return;
  foot_twist_.noalias() = meas.J_feet * meas.qvel;
  FrictionObserverInput& in = friction_in_;
  const auto f = wbc_.contact_forces();
  in.pyramid_mu = wbc_.pyramid_mu();
  for (int k = 0; k < 2; ++k) {
    const std::size_t ks = static_cast<std::size_t>(k);
    in.contact_scale[ks] = wbc_.contact_scale(kFeet[k]);
    in.sole_contact[ks] = meas.sole_contact[ks];
    const Mat3 R = meas.foot_rot.middleRows<3>(3 * k);
    const Vec3 v = foot_twist_.segment<3>(6 * k), w = foot_twist_.segment<3>(6 * k + 3);
    for (int j = 0; j < 4; ++j) {
      const int c = 4 * k + j;
      const Vec3 r = R * wbc_.model().corners[ks].col(j);
      in.point_vel.col(c) = v + w.cross(r);
      in.force.col(c) = f.segment<3>(3 * c);
    }
  }
  if (friction_.update(in, t).changed)
    wbc_.set_friction_coefficient(friction_.mu(), settings_.friction_observer.drive_low_friction_switch);
}

void RunningController::command_speed(double t) {
  const GaitSchedule& g = settings_.schedule;
  if (g.empty()) return;
  const int a = std::max(0, g.active(t));
  seg_changed_ = a != seg_;
  seg_ = a;
  const GaitSegment& s = g.segments[static_cast<std::size_t>(a)];
  asked_ = s.gait;
  const Vec3 target(s.v_ref.x(), s.v_ref.y(), 0.0);
  if (g.acc_mps2 <= 0.0) {
    v_cmd_ = target;
    return;
  }
  const Vec3 d = target - v_cmd_;
  const double step = g.acc_mps2 * dt_, nd = d.norm();
  v_cmd_ += nd > step ? (d * (step / nd)).eval() : d;
}

namespace {
/// The CoM and foot references and planned contacts, which both planners' outputs name alike.
template <class Output>
void copy_motion(const Output& o, GaitReference& r) {
  r.com_pos = o.com_pos;
  r.com_vel = o.com_vel;
  r.com_acc = o.com_acc;
  r.leg_force = o.leg_force;
  r.foot_pos = o.foot_pos;
  r.foot_vel = o.foot_vel;
  r.foot_acc = o.foot_acc;
  r.foot_contact = o.foot_contact;
}
}  // namespace

void RunningController::reference_from_running(const planner::PlannerOutput& o) {
  ref_.gait = hopping_ ? GaitKind::kHopping : GaitKind::kRunning;
  ref_.v_cmd = planner_->params().v_ref;
  copy_motion(o, ref_);
  ref_.cop = o.cop;
  ref_.support = o.subphase == planner::Subphase::kStance;
  ref_.stance_foot = static_cast<int>(o.stance_foot);
  ref_.phase_count = o.phase_count;
  ref_.phase_time_s = o.phase_time_s;
}

planner::PlannerInput RunningController::planner_input(const Measurement& meas) const {
  planner::PlannerInput in;
  const bool est = settings_.com_estimator.enabled;
  in.com_pos = est ? com_est_.pos() : meas.com_pos;
  in.com_vel = est ? com_est_.vel() : meas.com_vel;
  in.com_acc = acc_fb_;
  in.foot_pos[0] = meas.foot_pos.row(0).transpose();
  in.foot_pos[1] = meas.foot_pos.row(1).transpose();
  return in;
}

void RunningController::start(const Measurement& meas) {
  // both feet in stance at their measured poses, the torso upright
  for (int f = 0; f < 2; ++f) {
    const Vec3 p = meas.foot_pos.row(f).transpose();
    const Mat3 R = meas.foot_rot.middleRows<3>(3 * f);
    wbc_.set_foot_reference(kFeet[f], p, Vec3::Zero(), Vec3::Zero(), R, 0.0);
    wbc_.set_foot_mode(kFeet[f], wbc::FootMode::kStance, true);
    sw_[f].reset_stance();
    swing_[f].landed();
  }
  wbc_.set_torso_reference(Mat3::Identity(), Vec3::Zero(), Vec3::Zero());
  planned_prev_ = {true, true};
  acc_fb_.setZero();
}

bool RunningController::running_left_touchdown() const {
  const planner::PlannerOutput& o = planner_->output();
  return o.subphase == planner::Subphase::kStance && o.stance_foot == planner::Foot::kLeft &&
         o.phase_time_s < t_flight_ + 0.5 * dt_;
}

planner::PlannerStatus RunningController::plan_tick(double t, const Measurement& meas) {
  const planner::PlannerInput in = planner_input(meas);
  planner::PlannerStatus pst;
  if (k_ == 0) {
    start(meas);
    active_ = initial_gait_;
    if (active_ == GaitKind::kWalking) {
      walker_->set_velocity(target_speed());
      return walker_->reset(0.0, in);
    }
    fresh_reset_ = true;
    if (!settings_.schedule.empty()) planner_->set_velocity(v_cmd_);
    return planner_->reset(0.0, in, planner::Foot::kLeft);
  }
  const bool walking = active_ == GaitKind::kWalking || active_ == GaitKind::kStanding;
  if (walking) {
    if (seg_changed_ && active_ == GaitKind::kWalking && asked_ == GaitKind::kWalking)
      walker_->set_velocity(target_speed());
    if (asked_ == GaitKind::kStanding && active_ == GaitKind::kWalking) {
      walker_->request_stop();
      active_ = GaitKind::kStanding;
    }
    pst = walker_->update(t, in);
    const planner::WalkingOutput& w = walker_->output();
    if (asked_ == GaitKind::kRunning && w.phase == planner::WalkPhase::kSingleSupport &&
        w.stance_foot == planner::Foot::kLeft && w.phase_time_s < 0.5 * dt_) {
      // walk -> run (thesis 7.2, Fig. 7.10): the first tick of a left single support, the right
      // foot lifting: the running planner starts at a left touch-down from the measured state
      v_cmd_ = Vec3(w.v_cmd.x(), w.v_cmd.y(), 0.0);
      planner_->set_velocity(v_cmd_);
      pst = planner_->reset(t, in, planner::Foot::kLeft);
      fresh_reset_ = true;
      active_ = GaitKind::kRunning;
      gait_switched_at_s_ = t;
    }
    return pst;
  }
  if (!settings_.schedule.empty()) planner_->set_velocity(v_cmd_);
  pst = planner_->update(t, in);
  const PlannerSwitchSettings& ps = settings_.planner_switch;
  if (next_planner_ && std::isnan(switched_at_s_) && t >= ps.after_s - 1e-9 && running_left_touchdown()) {
    // the old planner's left touch-down tick: the new planner starts here
    planner_.swap(next_planner_);  // the old one is kept (no deallocation in the loop)
    if (!settings_.schedule.empty()) planner_->set_velocity(v_cmd_);
    pst = planner_->reset(t, in, planner::Foot::kLeft);
    switched_at_s_ = t;
  }
  if (walker_ && (asked_ == GaitKind::kWalking || asked_ == GaitKind::kStanding) && running_left_touchdown()) {
    // run -> walk: at a left touch-down, single support on the left foot with the right foot in
    // the air; the walking planner's command ramp starts at the measured CoM velocity
    const int r = 1;
    Vec3 v_swing;
    v_swing.noalias() = meas.J_feet.middleRows(6 * r, 3) * meas.qvel;
    walker_->set_velocity(target_speed());
    pst = walker_->reset_single_support(t, in, planner::Foot::kLeft, v_swing);
    if (asked_ == GaitKind::kStanding) walker_->request_stop();
    active_ = asked_;
    gait_switched_at_s_ = t;
    ContactSwitch& sw = sw_[r];
    if (!sw.stance()) {  // the swing now ends with the walking plan's single support
      sw.lift(sw.lift_off_time(), t - sw.lift_off_time() + walker_->params().single_support_s);
      swing_[r].landed();
    }
  }
  return pst;
}

void RunningController::update_push_state(double t, bool walking, const Measurement& meas) {
  // the push state the WBC's torso gains are scheduled by (WbcSettings::kp/kd_torso_push): a
  // measured sideways push (PushGateSettings). The lateral CoM velocity the planner was given this
  // tick and the running sum of the acceleration predicted for the tick that just ended (acc_pred_:
  // the WBC's planned contact forces / m, as the CoM estimate's prediction)
  const PushGateSettings& g = settings_.push_gate;
  const int size = static_cast<int>(lat_v_.size());
  const int prev = lat_head_;
  lat_head_ = lat_n_ == 0 ? 0 : (lat_head_ + 1) % size;
  const double vy = settings_.com_estimator.enabled ? com_est_.vel().y() : meas.com_vel.y();
  const double a = std::isfinite(acc_pred_.y()) ? acc_pred_.y() : 0.0;
  lat_v_[static_cast<std::size_t>(lat_head_)] = vy;
  lat_c_[static_cast<std::size_t>(lat_head_)] =
      lat_n_ == 0 ? 0.0 : lat_c_[static_cast<std::size_t>(prev)] + a * dt_;
  lat_n_ = std::min(lat_n_ + 1, size);
  lat_dv_ = 0.0;
  if (lat_n_ == size) {  // the oldest sample, window ticks ago, is the next slot
    const std::size_t old = static_cast<std::size_t>((lat_head_ + 1) % size);
    const std::size_t now = static_cast<std::size_t>(lat_head_);
    lat_dv_ = (lat_v_[now] - lat_v_[old]) - (lat_c_[now] - lat_c_[old]);
  }
  if (std::isfinite(lat_dv_) && std::abs(lat_dv_) >= g.lateral_dv_min_mps) lat_measured_until_ = t + g.hold_s;
  const bool lat = !walking && planner_->output().lateral_recovery;
  if (lat && !lateral_recovery_prev_) {
    // a forward or backward push that switches the recovery on has a lateral share ~0
    const planner::PlannerOutput& po = planner_->output();
    lateral_share_ok_ = po.lateral_cost >= g.lateral_share_min * po.timing_cost;
  }
  if (lat && lateral_share_ok_ && t <= lat_measured_until_ + 1e-9) push_state_ = true;
  if (!lat) {
    push_state_ = false;
    lateral_share_ok_ = false;
  }
  lateral_recovery_prev_ = lat;
  wbc_.set_push_recovery(push_state_);
}

Vec3 RunningController::target_speed() const {
  const GaitSchedule& g = settings_.schedule;
  if (g.empty()) return planner_->params().v_ref;
  // the segment command_speed() found for this tick
  const Vec3& v = g.segments[static_cast<std::size_t>(seg_)].v_ref;
  return Vec3(v.x(), v.y(), 0.0);
}

void RunningController::reference_from_walking(const planner::WalkingOutput& o) {
  ref_.gait = active_;
  ref_.v_cmd = Vec3(o.v_cmd.x(), o.v_cmd.y(), 0.0);
  copy_motion(o, ref_);
  ref_.cop = o.cmp;
  ref_.support = o.foot_contact[0] || o.foot_contact[1];
  ref_.stance_foot = static_cast<int>(o.stance_foot);
  ref_.phase_count = o.step_count;
  ref_.phase_time_s = o.phase_time_s;
}

double RunningController::swing_time() {
  if (active_ == GaitKind::kWalking || active_ == GaitKind::kStanding) return walker_->params().single_support_s;
  if (hopping_) return t_flight_;  // both feet land at the next touch-down
  // running: at the touch-down of the phase after next; the first swing after a reset (start,
  // walk -> run) one flight less
  const bool fresh = fresh_reset_;
  fresh_reset_ = false;
  return fresh ? t_stance_ + t_flight_ : t_stance_ + 2.0 * t_flight_;
}

const Command& RunningController::step(const Measurement& meas) {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point t0 = Clock::now();
  const double t = k_ * dt_;
  command_speed(t);
  if (k_ == 0) com_est_.reset(meas.com_pos, meas.com_vel);
  else com_est_.update(meas.com_pos, meas.com_vel, acc_pred_);
  const planner::PlannerStatus pst = plan_tick(t, meas);
  const bool walking = active_ == GaitKind::kWalking || active_ == GaitKind::kStanding;
  if (walking) {
    reference_from_walking(walker_->output());
  } else {
    reference_from_running(planner_->output());
  }
  const Clock::time_point t1 = Clock::now();
  acc_fb_ = ref_.com_acc;  // the reference acceleration is fed back at the next tick (thesis ch. 7)
  wbc_.set_com_acceleration(acc_fb_);
  wbc_.set_com_position(meas.com_pos);
  update_push_state(t, walking, meas);
  for (int f = 0; f < 2; ++f) {
    const std::size_t fi = static_cast<std::size_t>(f);
    const bool planned = ref_.foot_contact[fi];
    ContactSwitch& sw = sw_[fi];
    if (!walking && sw.stance() && planned && planner_->output().subphase == planner::Subphase::kStance) {
      // running/hopping: the contact ramp ends at the take-off tick, the end of the phase (contact_switch.hpp)
      // phase 1's period from the planner: the step-timing adaptation may have changed it
      const planner::PlannerOutput& po = planner_->output();
      const int left = po.phase_ticks - 1 - po.phase_tick;
      if (sw.begin_unload(t, t + left * dt_)) wbc_.set_foot_mode(kFeet[f], wbc::FootMode::kSwing);
    }
    if (walking && sw.unloading()) {  // a hand-over to walking mid-ramp: the foot stays loaded
      sw.cancel_unload();
      wbc_.set_foot_mode(kFeet[f], wbc::FootMode::kStance);
    }
    if (sw.unloading())  // the swing task of the ramp holds the planted foot
      wbc_.set_foot_reference(kFeet[f], ref_.foot_pos[fi], Vec3::Zero(), Vec3::Zero(), Mat3::Identity(), 0.0);
    if (sw.stance() && planned_prev_[fi] && !planned) {  // planned take-off
      sw.lift(t, swing_time());
      td_tick_seen_[fi] = -1;
      wbc_.set_foot_mode(kFeet[f], wbc::FootMode::kSwing);
    }
    planned_prev_[fi] = planned;
    if (sw.stance()) continue;
    if (!walking && !hopping_ && planner_->params().adapts_timing()) {
      // step timing: the foot in the air lands at phase 2's touch-down, which moves with phase 1's
      // adapted stance; the swing is re-timed from its lift-off (nothing else of the switch changes)
      const planner::PlannerOutput& po = planner_->output();
      if (po.subphase == planner::Subphase::kStance && static_cast<int>(po.stance_foot) != f) {
        std::int64_t& seen = td_tick_seen_[fi];
        if (seen >= 0 && po.next_touchdown_tick != seen)
          sw.lift(sw.lift_off_time(), sw.swing_time() + static_cast<double>(po.next_touchdown_tick - seen) * dt_);
        seen = po.next_touchdown_tick;
      }
    }
    if (sw.step(t, planned, meas.sole_contact[fi])) {
      swing_[fi].landed();
      wbc_.set_foot_mode(kFeet[f], wbc::FootMode::kStance);
      continue;
    }
    ref_pos_[fi] = ref_.foot_pos[fi];
    ref_vel_[fi] = ref_.foot_vel[fi];
    ref_acc_[fi] = ref_.foot_acc[fi];
    if (walking) {
      // the walking planner's flat swing lands at rest; a late foot keeps descending, x, y held
      const double late = t - sw.planned_touchdown_time();
      if (late > 0.0) {
        const double v = std::max(settings_.swing.late_descent_mps, 0.05);
        ref_pos_[fi].z() -= v * late;
        ref_vel_[fi] = Vec3(0.0, 0.0, -v);
        ref_acc_[fi].setZero();
      }
    } else {
      swing_[fi].update(t, sw, planner_->output(), meas, ref_pos_[fi], ref_vel_[fi], ref_acc_[fi]);
    }
    wbc_.set_foot_reference(kFeet[f], ref_pos_[fi], ref_vel_[fi], ref_acc_[fi], Mat3::Identity(), sw.progress(t));
  }
  if (settings_.friction_observer.enabled) observe_friction(t, meas);
  cmd_.wbc_status = wbc_.update(meas.M, meas.h, meas.qvel, meas.J_feet, meas.dJqd_feet, meas.foot_pos,
                                meas.foot_rot, meas.J_torso, meas.dJqd_torso, meas.torso_rot, meas.J_link,
                                meas.dJqd_link);
  cmd_.tau = wbc_.tau();
  acc_pred_ = acc_fb_;  // the acceleration this tick asks for: the WBC's contact forces, or the reference
  if (settings_.com_estimator.use_wbc_forces && cmd_.wbc_status == wbc::WbcStatus::kOk) {
    const auto f = wbc_.contact_forces();
    acc_pred_ = Vec3(0.0, 0.0, -gravity_);
    for (int j = 0; j < 8; ++j) acc_pred_ += f.segment<3>(3 * j) / wbc_.model().mass;
  }
  cmd_.planner_status = pst;
  ++k_;
  const Clock::time_point t2 = Clock::now();
  planner_ns_ += std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t0).count();
  wbc_ns_ += std::chrono::duration_cast<std::chrono::nanoseconds>(t2 - t1).count();
  return cmd_;
}

}  // namespace runsim::control
