/// \file run_log.hpp
/// The per-tick log of a closed-loop run: one preallocated row-major buffer per channel, written
/// from named fields (no row layout to keep in step with a reader). Channels and their meaning:
/// docs/log_format.md ("Point-mass channels" and "MuJoCo running channels").
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "runsim/common/fwd.hpp"

namespace runsim::mujoco {

class RunLog {
 public:
  /// Buffers for `capacity` ticks, n preview phases, nq/nv/n_act of the model.
  RunLog(int capacity, int n_preview, int nq, int nv, int n_act);
  RunLog(const RunLog&) = delete;
  RunLog& operator=(const RunLog&) = delete;

  int capacity() const { return capacity_; }
  int rows() const { return rows_; }
  void set_rows(int r) { rows_ = r; }

  /// (name, buffer) of every channel, in the order of docs/log_format.md (set-up only).
  const std::vector<std::pair<std::string, RowMat*>>& channels() const { return channels_; }

  RowMat t, status, com_pos, com_vel, com_acc, ref_com_pos, ref_com_vel, ref_com_acc, leg_force, ref_foot_pos,
      ref_foot_vel, ref_foot_acc, foot_contact, subphase, stance_foot, phase_count, phase_time, cop,
      footstep_target, footstep_desired, touch_down, take_off, qpos, qvel, torques, contact_forces,
      mujoco_contact_fz, foot_pos, foot_contact_actual, wbc_stance, contact_scale, wbc_status, qp_iterations,
      torso_tilt, base_pos, wbc_foot_ref, push_force, gait, v_cmd;

 private:
  void add(const char* name, RowMat& buf, int width);
  int capacity_;
  int rows_ = 0;
  std::vector<std::pair<std::string, RowMat*>> channels_;
};

}  // namespace runsim::mujoco
