/// \file friction_observer.hpp
/// Online estimate of the floor's friction coefficient from the stance feet's slip (ours, issue 12's
/// Monte Carlo: the floor is drawn in [0.5, 1] and the controller is told the nominal 1).
///
/// The estimate starts at the friction the controller is told (WbcSettings::mu) and only goes down.
/// Each tick, for each foot that is fully loaded (WBC contact scale 1, the sole touching, its planned
/// normal force at least min_normal_force_n), the fastest horizontal speed of its contact points
/// (v_foot + omega x r_c: a sole that spins slides at its corners) is compared with slip_speed_mps.
/// A foot that slides for slip_time_s in a row is an event: over the ticks of that slide, the largest
/// tangential-to-normal ratio (|f_x| + |f_y|) / f_z of the forces the WBC planned at its corners (each
/// corner carrying at least min_corner_share of the foot's normal force; the diamond of MuJoCo's
/// pyramidal cone, whole_body_controller.hpp) is a force the floor did not hold, so
///
///   mu <- max(mu_min, min(mu, max(ratio_factor * r_max, step_factor * mu)))
///
/// and the count of that foot starts again (a slide that goes on is a second event). A slide whose
/// r_max is at least max_pyramid_share of the pyramid the forces were planned in is no evidence (the
/// soft contact creeps at the pyramid's edge on any floor) and is counted in `ignored` only. The WBC's
/// pyramid (friction_margin mu) takes the estimate, and with drive_low_friction_switch also its
/// low-friction switch (mu < low_friction_mu: the yaw-momentum task's low-friction pair).
///
/// In the running controller the WBC's pyramid follows the estimate, so a slide that counts has
/// r_max < max_pyramid_share friction_margin mu (0.99 x 0.8 = 0.792 mu by default) and, with
/// ratio_factor <= 1, an event sets mu to max(mu_min, step_factor mu) whenever step_factor >= 0.792:
/// with the defaults (0.85) each event lowers the estimate by exactly x0.85 and r_max only decides
/// whether the slide counts; a smaller step_factor lets r_max set it. A floor that keeps sliding is
/// walked down in a few events, to mu_min at most (the lowest floor the controller is built for). A
/// stance that does not slide leaves the estimate as it is. update() does not allocate, throw or print.
#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>

#include "runsim/common/field_info.hpp"
#include "runsim/common/fwd.hpp"

namespace runsim::control {

/// Settings of the friction observer (defaults: off; the thresholds keep it silent on the nominal floor).
struct FrictionObserverSettings {
  bool enabled = false;              ///< lower the WBC's friction coefficient when a stance foot slides
  double slip_speed_mps = 0.1;       ///< a loaded contact point this fast horizontally slides, m/s
  double slip_time_s = 0.015;        ///< a foot sliding this long in a row is an event, s
  double min_normal_force_n = 100.0; ///< a foot counts only with at least this planned normal force, N
  double min_corner_share = 0.1;     ///< corners below this share of the foot's normal force give no ratio
  double ratio_factor = 1.0;         ///< the estimate after an event: ratio_factor x the largest planned ratio
  double mu_min = 0.5;               ///< the estimate never goes below this
  /// One event lowers the estimate to no less than this factor times it (small: straight to the ratio):
  /// the planned ratio of a slide can be far below the floor's mu (the simulator's forces are not the
  /// planned ones), so a floor must slide again and again to be walked down far.
  double step_factor = 0.85;
  /// The estimate also drives the WBC's low-friction switch (the yaw-momentum task's pair); off: only
  /// the pyramid takes it, the switch stays on the told mu (both measured on the Monte Carlo:
  /// docs/mujoco_run.md, "Monte Carlo: an online friction observer").
  bool drive_low_friction_switch = true;
  /// A slide is evidence only if its largest planned ratio is below this share of the pyramid the WBC
  /// had (FrictionObserverInput::pyramid_mu): at the pyramid's own edge even the nominal floor creeps.
  double max_pyramid_share = 0.99;
  /// The field table (units, ranges, docs; runsim/common/field_info.hpp): the config's source.
  static const std::vector<FieldInfo<FrictionObserverSettings>>& fields();
  /// Throws std::invalid_argument naming the offending field.
  void validate() const;
};

/// One tick's input: the two feet as the WBC sees them (left = 0; contact points 0..3 on the left foot,
/// 4..7 on the right, the WBC's layout).
struct FrictionObserverInput {
  std::array<double, 2> contact_scale{0.0, 0.0};   ///< the WBC's contact scale s_k of each foot
  std::array<bool, 2> sole_contact{false, false};  ///< the sole touches the floor (measured)
  Eigen::Matrix<double, 3, 8> point_vel = Eigen::Matrix<double, 3, 8>::Zero();  ///< contact-point velocities, world, m/s
  Eigen::Matrix<double, 3, 8> force = Eigen::Matrix<double, 3, 8>::Zero();      ///< planned contact forces, world, N
  double pyramid_mu = 0.8;  ///< the diamond coefficient the forces were planned within (friction_margin mu)
};

/// The estimate after a tick.
struct FrictionObserverOutput {
  double mu = 1.0;                       ///< the floor friction the controller now assumes
  bool changed = false;                  ///< this tick lowered it
  int events = 0;                        ///< slides that lowered (or tried to lower) it so far
  std::array<bool, 2> sliding{false, false};  ///< each foot's points slide this tick
  double last_ratio = 0.0;               ///< the largest planned ratio of the last event
  double first_event_s = -1.0;           ///< time of the first event (-1: none), s
  double first_ratio = 0.0;              ///< the largest planned ratio of the first event
  int ignored = 0;                       ///< slides at the pyramid's edge (max_pyramid_share), left out
};

class FrictionObserver {
 public:
  FrictionObserver() = default;
  /// \throws std::invalid_argument for bad settings, dt_s <= 0 or mu_told <= 0.
  FrictionObserver(const FrictionObserverSettings& settings, double dt_s, double mu_told);

  /// Start again from the told friction.
  void reset();
  /// One tick at time t (s). A disabled observer, or non-finite input, leaves the estimate.
  const FrictionObserverOutput& update(const FrictionObserverInput& in, double t);

  const FrictionObserverOutput& output() const { return out_; }
  double mu() const { return out_.mu; }
  const FrictionObserverSettings& settings() const { return s_; }
  /// Ticks of sliding in a row that make an event (slip_time_s / dt, at least 1).
  int slip_ticks() const { return n_slip_; }

 private:
  FrictionObserverSettings s_;
  double mu_told_ = 1.0;
  int n_slip_ = 1;
  std::array<int, 2> count_{0, 0};
  std::array<double, 2> r_max_{0.0, 0.0};
  FrictionObserverOutput out_;
};

}  // namespace runsim::control
