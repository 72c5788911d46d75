/// \file gait_schedule.hpp
/// What the robot is asked to do over time: a list of segments (from time t_s on, this gait at
/// this speed), given as data before the run, like the push schedule of the closed loop.
///
///  * The commanded speed of the active segment is approached at `acc_mps2` (a rate limit of the
///    velocity command, per tick; 0 steps it) and given to the active planner every tick
///    (RunningPlanner::set_velocity, WalkingPlanner::set_velocity).
///  * A change of gait takes effect at the next hand-over point of the gait being left (thesis
///    7.2 switches at the start of a left stance), not at t_s: the controller waits for it.
///  * An empty schedule keeps the planner's own v_ref and gait for the whole run.
///
/// Fixed capacity (kMaxGaitSegments): the controller copies it once and never allocates for it.
#pragma once

#include <array>

#include "runsim/common/fwd.hpp"

namespace runsim::control {

/// The gaits behind the controller step.
enum class GaitKind : int {
  kRunning = 0,  ///< the running planner (thesis ch. 3-4), single-stance footsteps
  kHopping = 1,  ///< the running planner with double-stance footsteps (thesis 4.3); alone only
  kWalking = 2,  ///< the DCM walking planner, double-support phases
  kStanding = 3, ///< walking brought to a stop: the last step beside the stance foot, both feet down
};

const char* to_string(GaitKind g);

inline constexpr int kMaxGaitSegments = 16;

struct GaitSegment {
  double t_s = 0.0;                ///< from this time on (controller clock, tick * dt), s
  GaitKind gait = GaitKind::kRunning;
  Vec3 v_ref = Vec3::Zero();       ///< commanded CoM velocity from t_s on, m/s (z ignored)
};

struct GaitSchedule {
  std::array<GaitSegment, kMaxGaitSegments> segments{};
  int n = 0;                       ///< segments in use (0: no schedule)
  double acc_mps2 = 0.5;           ///< rate limit of the commanded speed, m/s^2 (0: steps)

  /// Append a segment; false when full.
  bool add(const GaitSegment& s);
  /// Index of the segment active at time t (the last with t_s <= t), -1 before the first.
  int active(double t) const;
  /// Throws std::invalid_argument naming the problem: n out of range, the first segment not at
  /// t = 0, times not increasing, a non-finite speed, acc_mps2 < 0, hopping mixed with another
  /// gait, standing as the first gait or followed by anything, a speed on a standing segment.
  void validate() const;
  bool empty() const { return n == 0; }
  /// The gait of the first segment (the one the run starts with); kRunning when empty.
  GaitKind first_gait() const { return n > 0 ? segments[0].gait : GaitKind::kRunning; }
  /// Whether any segment uses one of the walking planner's gaits (walking or standing).
  bool needs_walking() const;
  bool needs_running() const;
};

}  // namespace runsim::control
