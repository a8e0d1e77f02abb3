#!/usr/bin/env bash
# The README's main job: build, then run cacc-predict on its built-in defaults (the shipped model,
# models/default.h5, on a simulated sample log), writing ./predictions/.
set -euo pipefail
cd "$(dirname "$0")/.."
[ "${SKIP_DEPS:-0}" = 1 ] || bash scripts/install-deps.sh
bash scripts/build.sh
build/bin/cacc-predict
