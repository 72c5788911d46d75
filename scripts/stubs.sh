#!/usr/bin/env bash
# Regenerate the committed type stubs of the C++ extension (python/runsim/_core/*.pyi) with
# pybind11-stubgen (the 'test' extra) from the runsim._core that Python imports: after changing
# bindings/, rebuild the extension, then run this. tests/python/test_stubs.py fails while they are stale.
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-python}"
PYTHON="${PYTHON:-.venv/bin/python}"
# default arguments that pybind11 can only print as '<... object at 0x...>' become '...'
"$PYTHON" -m pybind11_stubgen runsim._core -o "$out" \
  --ignore-invalid-expressions '<.* object at 0x[0-9a-f]+>' >/dev/null
