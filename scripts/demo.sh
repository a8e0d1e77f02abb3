#!/usr/bin/env bash
# The README's main job: build, then classify the bundled sample batch with the bundled model.
set -euo pipefail
cd "$(dirname "$0")/.."
[ "${SKIP_DEPS:-0}" = 1 ] || bash scripts/install-deps.sh
bash scripts/build.sh
build/bin/cacc-predict --model tests/reference/thesis_net.model.h5 --raw \
  --input tests/reference/thesis_net.io.h5 --csv predictions.csv
