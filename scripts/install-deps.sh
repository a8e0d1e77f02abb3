#!/usr/bin/env bash
# Installs the Debian packages the build and the tests need: python3-numpy, python3-h5py (and pip
# and setuptools, to install it) for the Python package's tests (python/), not PyTorch, matplotlib or scikit-learn (the reference
# implementations regenerate fixtures, see tests/reference/make_fixtures.py; the Python package's
# PyTorch round trip runs where python3-torch is installed and is skipped where not).
set -euo pipefail
SUDO=""
[ "$(id -u)" = 0 ] || SUDO=sudo
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update
$SUDO apt-get install -y --no-install-recommends \
  g++ cmake make ninja-build \
  libxsimd-dev libhdf5-dev libfftw3-dev libkissfft-dev libopencv-dev libpng-dev libdeflate-dev liborocos-kdl-dev libeigen3-dev \
  libboost-test-dev libcli11-dev libbenchmark-dev nlohmann-json3-dev libopenmpi-dev openmpi-bin \
  libmatio-dev libsoxr-dev libssl-dev clang libclang-rt-dev python3-numpy python3-h5py python3-pip python3-setuptools
