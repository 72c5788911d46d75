/// \file planner_test_util.hpp
/// Helpers shared by the planner tests: the Table A.2 start and ideal-tracking feedback.
#pragma once

#include "runsim/planner/running_planner.hpp"

namespace runsim::planner::test {

/// Table A.2 start: CoM at (0, 0, 0.85) m moving at (vx, vy, 0) m/s, feet at y = +-0.1 m.
inline PlannerInput initial_state(double vx = 0.5, double vy = 0.0) {
  PlannerInput in;
  in.com_pos = Vec3(0.0, 0.0, 0.85);
  in.com_vel = Vec3(vx, vy, 0.0);
  in.foot_pos[0] = Vec3(0.0, 0.1, 0.0);
  in.foot_pos[1] = Vec3(0.0, -0.1, 0.0);
  return in;
}

/// The robot's timing (Table A.3: 2 Hz, 62 % stance): T_f = 0.19 s, T_s = 0.31 s, the rest default.
inline PlannerParams robot_timing_params() {
  PlannerParams p;
  p.flight_time_s = 0.19;
  p.stance_time_s = 0.31;
  return p;
}

/// Ideal tracking (thesis ch. 5): the reference at t + dt is the next measured state.
inline PlannerInput feed_back(const PlannerOutput& o) {
  PlannerInput in;
  in.com_pos = o.com_pos;
  in.com_vel = o.com_vel;
  in.com_acc = o.com_acc;
  in.foot_pos = o.foot_pos;
  return in;
}

}  // namespace runsim::planner::test
