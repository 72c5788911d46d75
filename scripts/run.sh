#!/usr/bin/env bash
# The main job: set up, then the robot runs 20 s from a standstill at 0.5 m/s in MuJoCo (thesis
# ch. 7: planner + whole-body controller in the loop), with its figures (Figs. 7.3-7.6) and an
# MP4. Writes runs/main/ (or the folder given as the first argument; an earlier run there is
# replaced) and prints where everything is. The point-mass experiment of chapter 5 is one
# command too: .venv/bin/runsim experiment standstill
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
out="${1:-runs/main}"
mkdir -p "$out"
force=""
[ -n "$(ls -A "$out")" ] && force="--force"  # only a run folder is ever cleared (runsim refuses others)
export MUJOCO_GL="${MUJOCO_GL:-egl}"
.venv/bin/runsim mujoco run --config mujoco_run --duration 20 --speed 0.5 --video --out "$out" $force
echo "== done: $out"
echo "   results:  $out/results.md, $out/results.json"
echo "   figures:  $out/plots/robot_topview.png, robot_sideview.png, robot_feet.png, robot_leg_force.png, robot_torques.png"
echo "   video:    $out/video/run.mp4"
echo "   log:      $out/log.npz (redraw the figures: .venv/bin/runsim plot $out)"
