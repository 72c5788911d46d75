/// \file swing_reference.hpp
/// The swing-foot reference sent to the WBC (ours, on top of the planner's swing spline of
/// eq. 3.32; docs/mujoco_run.md):
///  * lift-off profile: the rising half of the z reference leaves the floor at the planned take-off
///    with an upward speed `lift_velocity_mps` instead of at rest (the planner's quintic plus
///    v H b(s / H), b(x) = x (1 - x)^3 (1 + 3 x) >= 0: the same apex, reached at rest); from
///    rest the reference rose 0.7 mm in the first 30 ms and the foot stayed on the floor. The
///    default 0.05 m/s is the largest measured speed that keeps the 0.5 m/s start converging by
///    2 s: 0.07-0.5 m/s lift cleaner (flight share 38.1 % of 38 %, no force after take-off) but
///    enlarge the start-up's lateral footstep transient, which then converges at 2.5 s
///    (docs/mujoco_run.md, "Lift-off and flight share");
///  * landing profile: the descending half of the z reference ends at the floor at the planned
///    touch-down with a downward speed `landing_velocity_mps` instead of at rest (a quintic from
///    the apex at rest to (z_floor, -v, 0)); the rest-to-rest tail let soft contacts close early;
///  * horizontal blend: in the flight after lift-off the foot cannot follow the planner's x, y;
///    at the other foot's first planned-contact tick the reference restarts at the measured foot
///    state and returns to the planner's by the planned touch-down (`kBlend`: planner + a quintic
///    offset to rest; `kRebase`: a quintic re-planned each tick from its own state to the target);
///  * late descent: a foot past its planned touch-down keeps descending at
///    max(late_descent_mps, landing_velocity_mps), x, y held.
#pragma once

#include <vector>

#include "runsim/common/field_info.hpp"
#include "runsim/common/fwd.hpp"
#include "runsim/control/contact_switch.hpp"
#include "runsim/control/measurement.hpp"

namespace runsim::control {

enum class SwingXy : int { kPlanner = 0, kBlend = 1, kRebase = 2 };

struct SwingSettings {
  double landing_velocity_mps = 0.8;  ///< downward foot speed at the planned touch-down (0: planner's)
  double late_descent_mps = 0.3;      ///< a late foot keeps descending at least this fast
  double lift_velocity_mps = 0.05;    ///< upward foot speed at the planned take-off (0: planner's)
  SwingXy swing_xy = SwingXy::kBlend; ///< horizontal swing reference
  double swing_xy_lead_s = 0.0;       ///< blend/rebase end this long before the planned touch-down
  /// The field table (units, ranges, docs; runsim/common/field_info.hpp): the config's source.
  static const std::vector<FieldInfo<SwingSettings>>& fields();
  /// Throws std::invalid_argument naming the offending field.
  void validate() const;
};

/// The reference of one foot. Call update() every tick the foot is in swing (after the
/// planner's update), and landed() when it switches to stance.
class SwingReference {
 public:
  SwingReference() = default;
  /// z_floor: floor height of the foot point (z_floor + foot height); z_apex: apex height.
  SwingReference(const SwingSettings& s, int foot, double dt_s, double z_land, double z_apex);

  /// Turn the planner's reference of this foot (pos, vel, acc at t + dt) into the WBC's.
  void update(double t, const ContactSwitch& sw, const planner::PlannerOutput& plan,
              const Measurement& meas, Vec3& pos, Vec3& vel, Vec3& acc);
  void landed() { xy_on_ = false; }

 private:
  void lift_z(double t, const ContactSwitch& sw, Vec3& pos, Vec3& vel, Vec3& acc) const;
  void landing_z(double t, const ContactSwitch& sw, Vec3& pos, Vec3& vel, Vec3& acc) const;
  void swing_xy(double t, const ContactSwitch& sw, const planner::PlannerOutput& plan,
                const Measurement& meas, Vec3& pos, Vec3& vel, Vec3& acc);

  SwingSettings s_;
  int f_ = 0;
  double dt_ = 1e-3;
  double z_land_ = 0.0, z_apex_ = 0.0;
  double v_late_ = 0.0;
  bool xy_on_ = false;     ///< past the rebase tick of this swing
  Vec2 st_p_ = Vec2::Zero(), st_v_ = Vec2::Zero(), st_a_ = Vec2::Zero();  ///< blend offset / own state
  double xy_t0_ = 0.0, xy_T_ = 0.0, xy_sref_ = 0.0;
};

}  // namespace runsim::control
