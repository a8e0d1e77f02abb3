#!/usr/bin/env bash
# Trains the causal real-time model of docs/realtime.md and scores it in the loop beside the
# observer threshold baseline: 16 simulated 5-minute logs -> fixed-dB tensors of causal windows
# (decision point 10 ms before the window's end), collisions labelled only on the joints that feel
# them -> ThesisNet -> cacc-replay on 2 unseen 5-minute logs.
#   scripts/make-realtime-model.sh [BUILD_DIR] [OUT.h5]      (defaults: build, realtime.h5)
set -euo pipefail
# The calibrated sensing model (docs/simulator.md), as the shipped models; SENSOR=legacy gives the
# logs of the docs' legacy rows.
sensor=${SENSOR:-calibrated}
cd "$(dirname "$0")/.."
bin=${1:-build}/bin
out=${2:-realtime.h5}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for s in $(seq 5001 5016); do "$bin/cacc-simulate" --sensor "$sensor" --seed "$s" --duration 300 --out "$work/train-$s.h5" > /dev/null; done
for s in 7001 7002; do "$bin/cacc-simulate" --sensor "$sensor" --seed "$s" --duration 300 --out "$work/test-$s.h5" > /dev/null; done
"$bin/cacc-dataset" --logs "$work"/train-*.h5 --out "$work/train.h5" --representation fixed_db \
  --split-by log --test-fraction 0 --max-per-class 20000 --lead 90 --label-by-link --seed 1
"$bin/cacc-train" --dataset "$work/train.h5" --model "$out" --epochs 10 --seed 1 \
  --threads "${THREADS:-2}" --log-dir "$work/history"
for s in 7001 7002; do
  "$bin/cacc-replay" --log "$work/test-$s.h5" --model "$out" --collision-probability 0.95 \
    --baseline-train-logs "$work"/train-500[1-8].h5
done
