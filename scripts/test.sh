#!/usr/bin/env bash
# Set up, then run every test: the C++ unit tests under ctest and the Python tests under pytest.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
jobs="${RUNSIM_JOBS:-2}"
echo "== C++ tests (ctest)"
# the C++ closed loop's tests link the libmujoco of the venv's PyPI mujoco (found through its Python)
cmake -S . -B build/ctest -DRUNSIM_BUILD_TESTS=ON -DRUNSIM_BUILD_PYTHON=OFF -DCMAKE_BUILD_TYPE=Release \
      -DPython_EXECUTABLE="$PWD/.venv/bin/python" >/dev/null
cmake --build build/ctest -j "$jobs"
ctest --test-dir build/ctest --output-on-failure -j "$jobs"
echo "== Python tests (pytest)"
export MUJOCO_GL="${MUJOCO_GL:-egl}"
.venv/bin/python -m pytest -q tests/python
