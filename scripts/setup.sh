#!/usr/bin/env bash
# Set up everything runsim needs on a fresh Debian 12 machine with Python 3.11:
# Debian packages (Eigen, GoogleTest, Google Benchmark, ccache, Mesa for off-screen rendering),
# a virtual environment in .venv, and runsim built and installed into it with its test extras.
# Idempotent: a second run only rebuilds what changed (build/ and ccache are kept).
set -euo pipefail
cd "$(dirname "$0")/.."

APT_PACKAGES=(build-essential libeigen3-dev libgtest-dev libbenchmark-dev ccache
              libegl1 libgl1-mesa-dri libegl-mesa0 libosmesa6)
missing=()
for p in "${APT_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "== apt-get install ${missing[*]}"
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
fi
command -v cmake >/dev/null || { echo "== pip install cmake ninja"; python3 -m pip install -q cmake ninja; }

if [ ! -x .venv/bin/python ]; then
  echo "== python3 -m venv .venv"
  python3 -m venv .venv
fi
.venv/bin/python -m pip install -q --upgrade pip
echo "== pip install .[test,bench] (builds the C++ extension)"
.venv/bin/python -m pip install -q ".[test,bench]"
