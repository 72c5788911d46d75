#include "runsim/mujoco/run_log.hpp"

namespace runsim::mujoco {

RunLog::RunLog(int capacity, int n, int nq, int nv, int n_act) : capacity_(capacity) {
  add("t", t, 1);
  add("status", status, 1);
  add("com_pos", com_pos, 3);
  add("com_vel", com_vel, 3);
  add("com_acc", com_acc, 3);
  add("ref_com_pos", ref_com_pos, 3);
  add("ref_com_vel", ref_com_vel, 3);
  add("ref_com_acc", ref_com_acc, 3);
  add("leg_force", leg_force, 3);
  add("ref_foot_pos", ref_foot_pos, 6);
  add("ref_foot_vel", ref_foot_vel, 6);
  add("ref_foot_acc", ref_foot_acc, 6);
  add("foot_contact", foot_contact, 2);
  add("subphase", subphase, 1);
  add("stance_foot", stance_foot, 1);
  add("phase_count", phase_count, 1);
  add("phase_time", phase_time, 1);
  add("cop", cop, 2);
  add("footstep_target", footstep_target, 2 * n);
  add("footstep_desired", footstep_desired, 2 * n);
  add("touch_down", touch_down, 6 * n);
  add("take_off", take_off, 6 * n);
  add("qpos", qpos, nq);
  add("qvel", qvel, nv);
  add("torques", torques, n_act);
  add("contact_forces", contact_forces, 24);
  add("mujoco_contact_fz", mujoco_contact_fz, 2);
  add("foot_pos", foot_pos, 6);
  add("foot_contact_actual", foot_contact_actual, 2);
  add("wbc_stance", wbc_stance, 2);
  add("contact_scale", contact_scale, 2);
  add("wbc_status", wbc_status, 1);
  add("qp_iterations", qp_iterations, 1);
  add("torso_tilt", torso_tilt, 1);
  add("base_pos", base_pos, 3);
  add("wbc_foot_ref", wbc_foot_ref, 6);
  add("push_force", push_force, 3);
  add("gait", gait, 1);
  add("v_cmd", v_cmd, 3);
}

void RunLog::add(const char* name, RowMat& buf, int width) {
  buf = RowMat::Zero(capacity_, width);
  channels_.emplace_back(name, &buf);
}

}  // namespace runsim::mujoco
