#!/usr/bin/env bash
# The README's main job: build what it needs (cacc-predict, not the tests), then run cacc-predict
# on its built-in defaults: the shipped model (models/default.h5) in the real-time loop over a
# built-in 5-minute simulated log, writing ./predictions/.
set -euo pipefail
cd "$(dirname "$0")/.."
[ "${SKIP_DEPS:-0}" = 1 ] || bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)" --target cacc-predict
build/bin/cacc-predict
