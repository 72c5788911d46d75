#include "runsim/control/swing_reference.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "runsim/common/quintic.hpp"

namespace runsim::control {

const std::vector<FieldInfo<SwingSettings>>& SwingSettings::fields() {
  static const std::vector<FieldInfo<SwingSettings>> table = [] {
    FieldTable<SwingSettings> t;
    RUNSIM_FIELD(t, landing_velocity_mps, "m/s",
                 "downward foot speed at the planned touch-down: the descending half of the swing's z reference "
                 "ends at the floor with this speed (0: the planner's quintic, which ends at rest and creeps in; ours)")
        .range(0.0, 2.0);
    RUNSIM_FIELD(t, lift_velocity_mps, "m/s",
                 "upward foot speed at the planned take-off: the rising half of the swing's z reference is the "
                 "planner's quintic plus an offset that starts at this speed and ends at rest at the apex "
                 "(0: the planner's quintic, which starts at rest and leaves the foot on the floor; ours)")
        .range(0.0, 2.0);
    RUNSIM_FIELD(t, late_descent_mps, "m/s", "a late foot keeps descending at least this fast (ours)").range(0.0, 5.0);
    RUNSIM_FIELD(t, swing_xy, "",
                 "horizontal swing reference (cpp/control/swing_reference.hpp): planner = the planner's quintic; "
                 "blend = from the other foot's planned touch-down the measured foot state, blended back into the "
                 "planner's by swing_xy_lead_s before the planned touch-down; rebase = a quintic re-planned each "
                 "tick from its own state to the planner's target (ours)")
        .choice_names({"planner", "blend", "rebase"});
    RUNSIM_FIELD(t, swing_xy_lead_s, "s", "blend/rebase: the offset / quintic ends this long before the planned "
                 "touch-down (ours)")
        .range(0.0, 0.3);
    return t.take();
  }();
  return table;
}

void SwingSettings::validate() const { validate_fields(*this, fields(), "SwingSettings"); }

SwingReference::SwingReference(const SwingSettings& s, int foot, double dt_s, double z_land, double z_apex)
    : s_(s), f_(foot), dt_(dt_s), z_land_(z_land), z_apex_(z_apex),
      v_late_(std::max(s.late_descent_mps, s.landing_velocity_mps)) {}

void SwingReference::update(double t, const ContactSwitch& sw, const planner::PlannerOutput& plan,
                            const Measurement& meas, Vec3& pos, Vec3& vel, Vec3& acc) {
  if (s_.swing_xy != SwingXy::kPlanner) swing_xy(t, sw, plan, meas, pos, vel, acc);
  if (s_.lift_velocity_mps > 0.0) lift_z(t, sw, pos, vel, acc);
  if (s_.landing_velocity_mps > 0.0) landing_z(t, sw, pos, vel, acc);
  const double late = t - sw.planned_touchdown_time();
  if (late > 0.0) {  // late touch-down: keep descending, x, y held
    pos.z() -= v_late_ * late;
    vel.z() = -v_late_;
    acc.z() = 0.0;
  }
}

// The planner's rising half runs over s = te - t_lo,planner in [0, H], H = T_swing / 2, where the
// planner's lift-off tick is one after the controller's (its contact flag is that of te = t + dt):
// s = t - lift_off_time(). Adding the quintic (0, v, 0) -> (0, 0, 0) over H gives the reference an
// upward speed v at the take-off tick and leaves the apex (position, rest) unchanged; the offset
// v H x (1 - x)^3 (1 + 3 x) is >= 0, so the foot is never sent lower than the planner's reference.
void SwingReference::lift_z(double t, const ContactSwitch& sw, Vec3& pos, Vec3& vel, Vec3& acc) const {
  const double H = 0.5 * sw.swing_time();
  const double s = t - sw.lift_off_time();
  if (H <= 0.0 || s < 0.0 || s >= H) return;
  double p, v, a;
  Quintic::through(0.0, s_.lift_velocity_mps, 0.0, 0.0, 0.0, 0.0, H).eval(s, p, v, a);
  pos.z() += p;
  vel.z() += v;
  acc.z() += a;
}

// The planner's references are evaluated at te = t + dt and its landing (contact flag on) is the
// first te >= t_land, i.e. te_land = t_td_planned + dt. Over the second half H = T_swing / 2 the
// z reference runs from the apex at rest to (z_land, -v, 0) at te_land: a quintic that stays above
// the floor until te_land (its offset from the rest-to-rest quintic is -v H c(x), c < 0 on (0, 1)).
void SwingReference::landing_z(double t, const ContactSwitch& sw, Vec3& pos, Vec3& vel, Vec3& acc) const {
  const double H = 0.5 * sw.swing_time();
  const double s = t + dt_ - (sw.planned_touchdown_time() + dt_ - H);
  if (s <= 0.0) return;
  if (s >= H) {
    pos.z() = z_land_;
    vel.z() = -s_.landing_velocity_mps;
    acc.z() = 0.0;
    return;
  }
  const Quintic q = Quintic::through(z_apex_, 0.0, 0.0, z_land_, -s_.landing_velocity_mps, 0.0, H);
  q.eval(s, pos.z(), vel.z(), acc.z());
}

void SwingReference::swing_xy(double t, const ContactSwitch& sw, const planner::PlannerOutput& plan,
                              const Measurement& meas, Vec3& pos, Vec3& vel, Vec3& acc) {
  const int o = 1 - f_;
  if (!xy_on_) {
    // the first tick with the other foot's planned contact: restart from the measured state
    if (!plan.foot_contact[static_cast<std::size_t>(o)]) return;
    st_p_ = meas.foot_pos.row(f_).head<2>().transpose();
    st_v_.noalias() = meas.J_feet.middleRows(6 * f_, 2) * meas.qvel;
    st_a_.setZero();
    xy_on_ = true;
    xy_t0_ = t;
    xy_T_ = sw.planned_touchdown_time() - s_.swing_xy_lead_s - t;
    if (s_.swing_xy == SwingXy::kBlend) {
      st_p_ -= pos.head<2>();
      st_v_ -= vel.head<2>();
    }
  }
  const double T = xy_T_, s = t - xy_t0_;
  if (s_.swing_xy == SwingXy::kBlend) {
    if (T > 1e-9 && s < T) {  // planner's + a quintic offset from the measured error to rest
      for (int i = 0; i < 2; ++i) {
        double p, v, a;
        Quintic::through(st_p_[i], st_v_[i], st_a_[i], 0.0, 0.0, 0.0, T).eval(s, p, v, a);
        pos[i] += p;
        vel[i] += v;
        acc[i] += a;
      }
    }
    return;
  }
  // rebase: a quintic re-planned each tick from its own state (at reference time s_ref) to the
  // planner's current target of this foot, at rest at the end
  const int k = (f_ == static_cast<int>(plan.stance_foot)) ? 0 : 1;
  const Vec2 tgt = plan.footstep_target.col(k);
  const double s_ref = s > 0.0 ? xy_sref_ : -dt_;
  const double T_rem = T - s_ref, ds = s - s_ref;
  if (T_rem <= 1e-9 || s >= T) {
    pos.head<2>() = tgt;
    vel.head<2>().setZero();
    acc.head<2>().setZero();
  } else {
    for (int i = 0; i < 2; ++i)
      Quintic::through(st_p_[i], st_v_[i], st_a_[i], tgt[i], 0.0, 0.0, T_rem)
          .eval(std::min(ds, T_rem), pos[i], vel[i], acc[i]);
  }
  st_p_ = pos.head<2>();
  st_v_ = vel.head<2>();
  st_a_ = acc.head<2>();
  xy_sref_ = s;
}

}  // namespace runsim::control
