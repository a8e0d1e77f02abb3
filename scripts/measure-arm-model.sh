#!/usr/bin/env bash
# Trains the whole-arm real-time model of docs/realtime.md ("The whole arm in one window") and
# scores it in the loop beside the observer threshold baseline: 96 simulated 5-minute logs ->
# profile_arm windows (one per decision point, all 7 joints; causal, decision point 10 ms before
# the window's end) -> ProfileArmNet -> cacc-replay on 6 unseen 5-minute logs, pooled.
#   scripts/measure-arm-model.sh [BUILD_DIR] [OUT.h5]      (defaults: build, arm.h5)
# About 25 minutes on 2 cores; TRAIN_LOGS=48 halves the training data.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-build}/bin
out=${2:-arm.h5}
n=${TRAIN_LOGS:-96}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for s in $(seq 5001 $((5000 + n))); do "$bin/cacc-simulate" --seed "$s" --duration 300 --out "$work/train-$s.h5" > /dev/null; done
for s in $(seq 7001 7006); do "$bin/cacc-simulate" --seed "$s" --duration 300 --out "$work/test-$s.h5" > /dev/null; done
"$bin/cacc-dataset" --logs "$work"/train-*.h5 --out "$work/train.h5" --representation profile_arm \
  --split-by log --test-fraction 0 --max-per-class $((625 * n)) --lead 90 --seed 1
"$bin/cacc-train" --dataset "$work/train.h5" --net profile_arm --model "$out" --epochs 15 --seed 1 \
  --threads "${THREADS:-2}"
for s in $(seq 7001 7006); do
  "$bin/cacc-replay" --log "$work/test-$s.h5" --model "$out" --collision-probability 0.95 \
    --confirm-collision 8 --baseline-train-logs "$work"/train-500[1-8].h5
done | tee "$work/replay.txt"
# Pooled over the logs: recall and false alarms per minute from the counts.
awk -F'[= ]' '/^collisions=/ {c += $2; f += $4; a += $6; m += $8}
  END {printf "pooled collisions=%d recall=%.3f false_alarms_per_min=%.2f minutes=%.1f\n", c, f / c, a / m, m}' \
  "$work/replay.txt"
