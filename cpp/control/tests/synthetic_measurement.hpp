/// \file synthetic_measurement.hpp
/// A Measurement of a synthetic robot for the controller's tests: Kangaroo's sizes (nv = 22,
/// 2 linkage constraints) with the seeded random, well-conditioned dynamics of the WBC's tests.
#pragma once

#include "runsim/control/measurement.hpp"
#include "wbc_test_problem.hpp"

namespace runsim::control::test {

inline Measurement synthetic_measurement(unsigned seed = 7) {
  const wbc::test::TickData tick = wbc::test::random_tick(seed);
  Measurement meas(22, 2);
  meas.M = tick.M;
  meas.h = tick.h;
  meas.qvel = tick.qdot;
  meas.J_feet = tick.J_feet;
  meas.dJqd_feet = tick.dJqd_feet;
  meas.foot_pos = tick.foot_pos;
  meas.foot_rot = tick.foot_rot;
  meas.J_torso = tick.J_torso;
  meas.dJqd_torso = tick.dJqd_torso;
  meas.torso_rot = tick.torso_rot;
  meas.J_link = tick.J_link;
  meas.dJqd_link = tick.dJqd_link;
  meas.com_pos = Vec3(0.0, 0.0, 0.72);
  return meas;
}

}  // namespace runsim::control::test
