#include "runsim/control/contact_switch.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace runsim::control {

const std::vector<FieldInfo<ContactSettings>>& ContactSettings::fields() {
  static const std::vector<FieldInfo<ContactSettings>> table = [] {
    FieldTable<ContactSettings> t;
    RUNSIM_FIELD(t, early_touchdown, "", "switch a swing foot to stance at its first sole/floor contact (ours)");
    RUNSIM_FIELD(t, early_fraction, "",
                 "contacts count only after this fraction of the planned swing (the descending half; ours)")
        .range(0.0, 1.0);
    RUNSIM_FIELD(t, late_timeout_s, "s",
                 "a foot still in the air this long after the planned touch-down is switched to stance (ours)")
        .range(0.0, 0.5);
    RUNSIM_FIELD(t, unload_lead_s, "s",
                 "the WBC's contact-scale ramp of a lifting foot starts this long before its planned take-off "
                 "(ours): wbc.ramp_time (0.03) = no force at the take-off tick; 0 = the ramp starts at take-off")
        .range(0.0, 0.1);
    return t.take();
  }();
  return table;
}

void ContactSettings::validate() const { validate_fields(*this, fields(), "ContactSettings"); }

void ContactSwitch::lift(double t, double swing_time) {
  stance_ = false;
  unloading_ = false;
  t_lo_ = t;
  swing_time_ = swing_time;
  t_td_planned_ = t + swing_time;
}

bool ContactSwitch::begin_unload(double t, double t_lift) {
  const double n = std::round(settings_.unload_lead_s / dt_);
  if (n < 1.0 || !stance_ || unloading_) return false;
  // the ramp steps once per tick from the tick it starts: its n-th step is at t_lift
  if (t < t_lift - (n - 1.0) * dt_ - 0.5 * dt_) return false;
  unloading_ = true;
  return true;
}

bool ContactSwitch::step(double t, bool planned, bool measured) {
  if (stance_) return true;
  const double elapsed = t - t_lo_;
  if (measured && settings_.early_touchdown && elapsed >= settings_.early_fraction * swing_time_) {
    land(t, false);
  } else if (!measured && t >= t_td_planned_ + settings_.late_timeout_s - 1e-12) {
    land(t, true);
  } else if (measured && !settings_.early_touchdown && planned) {
    land(t, false);
  }
  return stance_;
}

void ContactSwitch::land(double t, bool forced) {
  const double offset = t - t_td_planned_;
  stats_.count += 1;
  stats_.offset_sum_s += offset;
  stats_.offset_min_s = std::min(stats_.offset_min_s, offset);
  stats_.offset_max_s = std::max(stats_.offset_max_s, offset);
  if (forced) {
    stats_.forced += 1;
  } else if (offset < -0.5 * dt_) {
    stats_.early += 1;
  } else if (offset > 0.5 * dt_) {
    stats_.late += 1;
  }
  stance_ = true;
}

double ContactSwitch::progress(double t) const {
  if (swing_time_ <= 0.0) return 1.0;
  return std::clamp((t - t_lo_) / swing_time_, 0.0, 1.0);
}

}  // namespace runsim::control
