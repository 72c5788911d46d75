#!/usr/bin/env bash
# The main job: set up, then run experiment (a) of the thesis, a point-mass run from a standstill
# to 0.5 m/s with the optimal planner (Figs. 5.2-5.5). Writes log.npz, results and plots to
# runs/main/ (or the folder given as the first argument).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
out="${1:-runs/main}"
.venv/bin/runsim experiment standstill --out "$out"
echo "== done: $out/results.md, and $out/optimal-standstill/ (log.npz, results.json, plots/*.png)"
