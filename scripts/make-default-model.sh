#!/usr/bin/env bash
# Reproduces models/default.h5 (docs/default-model.md): simulated logs -> fixed-dB spectrogram
# tensors -> ThesisNet trained by cacc-train -> scored on freshly simulated logs.
#   scripts/make-default-model.sh [BUILD_DIR]      (default: build)
set -euo pipefail
# The shipped models and the figures in the docs were made with the legacy sensing model
# (docs/simulator.md); SENSOR=calibrated retrains on the calibrated simulator.
sensor=${SENSOR:-legacy}
cd "$(dirname "$0")/.."
bin=${1:-build}/bin
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for s in $(seq 1001 1012); do "$bin/cacc-simulate" --sensor "$sensor" --seed "$s" --out "$work/log-train-$s.h5" > /dev/null; done
for s in $(seq 2001 2004); do "$bin/cacc-simulate" --sensor "$sensor" --seed "$s" --out "$work/log-test-$s.h5" > /dev/null; done
"$bin/cacc-dataset" --logs "$work"/log-train-*.h5 --out "$work/train.h5" --representation fixed_db \
  --split-by log --test-fraction 0 --max-per-class 3000 --seed 1
"$bin/cacc-dataset" --logs "$work"/log-test-*.h5 --out "$work/test.h5" --representation fixed_db \
  --split-by log --test-fraction 0 --max-per-class 4000 --seed 2
"$bin/cacc-train" --dataset "$work/train.h5" --model models/default.h5 --epochs 12 --seed 1 \
  --threads "${THREADS:-2}" --log-dir "$work/history"
"$bin/cacc-evaluate" --model models/default.h5 --dataset "$work/test.h5" --split Train \
  --out "$work/evaluation"
"$bin/cacc-baseline" --train-logs "$work"/log-train-*.h5 --test-logs "$work"/log-test-*.h5 \
  --model models/default.h5 --out "$work/baseline"
