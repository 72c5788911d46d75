#include "runsim/control/friction_observer.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace runsim::control {

const std::vector<FieldInfo<FrictionObserverSettings>>& FrictionObserverSettings::fields() {
  static const std::vector<FieldInfo<FrictionObserverSettings>> table = [] {
    FieldTable<FrictionObserverSettings> t;
    RUNSIM_FIELD(t, enabled, "",
                 "lower the WBC's friction coefficient (pyramid and low-friction switch) when a loaded stance "
                 "foot slides (ours; cpp/control/friction_observer.hpp)");
    RUNSIM_FIELD(t, slip_speed_mps, "m/s", "a loaded contact point this fast horizontally counts as sliding")
        .range(1e-3, 10.0);
    RUNSIM_FIELD(t, slip_time_s, "s", "a foot sliding this long in a row is an event that lowers the estimate")
        .range(0.0, 1.0);
    RUNSIM_FIELD(t, min_normal_force_n, "N", "a foot counts only with at least this planned normal force")
        .range(0.0, 1e4);
    RUNSIM_FIELD(t, min_corner_share, "",
                 "corners below this share of the foot's planned normal force give no tangential-to-normal ratio")
        .range(0.0, 1.0);
    RUNSIM_FIELD(t, ratio_factor, "",
                 "the estimate after an event: this times the largest planned corner ratio of the slide")
        .range(0.1, 1.0);
    RUNSIM_FIELD(t, max_pyramid_share, "",
                 "a slide counts only if its largest planned ratio is below this share of the WBC's pyramid "
                 "(friction_margin mu): at the pyramid's edge the nominal floor creeps too")
        .range(0.0, 1.0);
    RUNSIM_FIELD(t, mu_min, "", "the estimate never goes below this (the lowest floor the controller is made for)")
        .range(0.05, 5.0);
    RUNSIM_FIELD(t, step_factor, "",
                 "one event lowers the estimate to no less than this factor times it (small: straight to the slide's "
                 "planned ratio)")
        .range(0.05, 1.0);
    RUNSIM_FIELD(t, drive_low_friction_switch, "",
                 "the estimate also drives the WBC's low-friction switch (the yaw-momentum task's pair); off: only "
                 "the pyramid takes it");
    return t.take();
  }();
  return table;
}

void FrictionObserverSettings::validate() const { validate_fields(*this, fields(), "FrictionObserverSettings"); }

FrictionObserver::FrictionObserver(const FrictionObserverSettings& s, double dt_s, double mu_told)
    : s_(s), mu_told_(mu_told) {
  s.validate();
  if (!(dt_s > 0.0)) throw std::invalid_argument("FrictionObserver: dt must be > 0");
  if (!(mu_told > 0.0)) throw std::invalid_argument("FrictionObserver: the told friction must be > 0");
  n_slip_ = std::max(1, static_cast<int>(std::lround(s.slip_time_s / dt_s)));
  reset();
}

void FrictionObserver::reset() {
  count_ = {0, 0};
  r_max_ = {0.0, 0.0};
  out_ = FrictionObserverOutput{};
  out_.mu = mu_told_;
}

const FrictionObserverOutput& FrictionObserver::update(const FrictionObserverInput& in, double t) {
  out_.changed = false;
  out_.sliding = {false, false};
  if (!s_.enabled) return out_;
  if (!in.point_vel.allFinite() || !in.force.allFinite()) return out_;
  for (int k = 0; k < 2; ++k) {
    const auto ks = static_cast<std::size_t>(k);
    double fn = 0.0;
    for (int j = 0; j < 4; ++j) fn += std::max(0.0, in.force(2, 4 * k + j));
    const bool loaded = in.contact_scale[ks] >= 1.0 && in.sole_contact[ks] && fn >= s_.min_normal_force_n;
    double v = 0.0, r = 0.0;
    if (loaded) {
      for (int j = 0; j < 4; ++j) {
        const int c = 4 * k + j;
        const double fz = in.force(2, c);
        if (fz <= 0.0) continue;  // an unloaded corner does not hold the sole
        v = std::max(v, std::hypot(in.point_vel(0, c), in.point_vel(1, c)));
        if (fz >= s_.min_corner_share * fn) r = std::max(r, (std::abs(in.force(0, c)) + std::abs(in.force(1, c))) / fz);
      }
    }
    if (!(loaded && v > s_.slip_speed_mps)) {
      count_[ks] = 0;
      r_max_[ks] = 0.0;
      continue;
    }
    out_.sliding[ks] = true;
    r_max_[ks] = std::max(r_max_[ks], r);
    if (++count_[ks] < n_slip_) continue;
    const double r_slide = r_max_[ks];
    count_[ks] = 0;
    r_max_[ks] = 0.0;
    if (!(r_slide < s_.max_pyramid_share * in.pyramid_mu)) {  // at the pyramid's edge: creep, not the floor
      ++out_.ignored;
      continue;
    }
    // an event: the floor did not hold the largest ratio the WBC planned over this slide
    const double mu = std::max(s_.mu_min, std::min(out_.mu, std::max(s_.ratio_factor * r_slide, s_.step_factor * out_.mu)));
    ++out_.events;
    out_.last_ratio = r_slide;
    if (out_.first_event_s < 0.0) {
      out_.first_event_s = t;
      out_.first_ratio = r_slide;
    }
    if (mu < out_.mu) {
      out_.mu = mu;
      out_.changed = true;
    }
  }
  return out_;
}

}  // namespace runsim::control
