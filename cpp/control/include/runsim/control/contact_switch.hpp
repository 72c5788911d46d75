/// \file contact_switch.hpp
/// Per-foot stance/swing state machine between the planner's planned contacts and the measured
/// ones (ours; the thesis says only that the contacts follow the planner's phases).
///
///  * stance -> unloading `unload_lead_s` before the planner's take-off of that foot
///    (begin_unload()): the controller starts the WBC's contact-scale ramp there instead of at the
///    take-off, so that the scale at the take-off tick is 1 - unload_lead_s / ramp_time (0 when the
///    lead is the ramp time): the ramp that started at the take-off held the lifting foot on the
///    floor at ~8 N for 20-28 ms and cut the flight share from 38 % to 33.5 %;
///  * stance -> swing at the planner's take-off of that foot (lift(), called by the controller);
///  * swing -> stance at the *measured* touch-down (a sole touches the floor, early or on time),
///    accepted only after `early_fraction` of the planned swing, so that the lifting foot's last
///    contact does not count;
///  * a foot still in the air `late_timeout_s` after its planned touch-down is switched to
///    stance anyway (counted as forced).
/// The planner's own clock is never changed by an early or late touch-down (fixed timing).
#pragma once

#include <limits>
#include <vector>

#include "runsim/common/field_info.hpp"

namespace runsim::control {

/// Settings of the contact switch (defaults: ours, see docs/mujoco_run.md).
struct ContactSettings {
  bool early_touchdown = true;   ///< switch a swing foot to stance at its first sole/floor contact
  double early_fraction = 0.5;   ///< contacts count only after this fraction of the planned swing
  double late_timeout_s = 0.05;  ///< a foot in the air this long after the planned touch-down lands anyway
  double unload_lead_s = 0.03;   ///< the contact-scale ramp starts this long before the planned take-off
  /// The field table (units, ranges, docs; runsim/common/field_info.hpp): the config's source.
  static const std::vector<FieldInfo<ContactSettings>>& fields();
  /// Throws std::invalid_argument naming the offending field.
  void validate() const;
};

/// Touch-down statistics of one foot (no allocation: running sums).
struct TouchdownStats {
  int early = 0;     ///< landed more than half a tick before the planned touch-down
  int late = 0;      ///< landed more than half a tick after it (within the timeout)
  int forced = 0;    ///< switched to stance by the timeout
  int count = 0;     ///< all landings
  double offset_sum_s = 0.0;   ///< sum of (actual - planned) touch-down times
  double offset_min_s = std::numeric_limits<double>::infinity();
  double offset_max_s = -std::numeric_limits<double>::infinity();
};

class ContactSwitch {
 public:
  ContactSwitch() = default;
  ContactSwitch(const ContactSettings& settings, double dt_s) : settings_(settings), dt_(dt_s) {}

  /// Put the foot in stance (start-up).
  void reset_stance() { stance_ = true; unloading_ = false; t_td_planned_ = std::numeric_limits<double>::infinity(); }
  /// Lift the foot at time t for a planned swing of `swing_time` seconds.
  void lift(double t, double swing_time);
  /// A stance foot whose planned take-off is the tick at time t_lift (the tick at which lift() will
  /// be called): true exactly once, at the first tick t >= t_lift - (n - 1) dt, n = round(
  /// unload_lead_s / dt), so that a ramp advanced at every tick from this one on has taken its
  /// n-th step at t_lift. Always false when n = 0 (the ramp then starts at lift(), as before).
  bool begin_unload(double t, double t_lift);
  /// Between begin_unload() and lift(): in stance, the contact scale ramping down.
  bool unloading() const { return unloading_; }
  /// Back to a loaded stance (a hand-over to a gait without this take-off).
  void cancel_unload() { unloading_ = false; }
  /// One tick at time t with the planned and measured contact: returns the mode (true = stance).
  bool step(double t, bool planned, bool measured);

  bool stance() const { return stance_; }
  double lift_off_time() const { return t_lo_; }
  double swing_time() const { return swing_time_; }
  double planned_touchdown_time() const { return t_td_planned_; }
  /// Swing progress in [0, 1] (sets the time-varying swing weight).
  double progress(double t) const;
  const TouchdownStats& stats() const { return stats_; }

 private:
  void land(double t, bool forced);

  ContactSettings settings_;
  double dt_ = 1e-3;
  bool stance_ = true;
  bool unloading_ = false;
  double t_lo_ = 0.0;
  double swing_time_ = 0.0;
  double t_td_planned_ = std::numeric_limits<double>::infinity();
  TouchdownStats stats_;
};

}  // namespace runsim::control
