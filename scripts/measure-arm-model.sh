#!/usr/bin/env bash
# Trains the whole-arm real-time model of docs/realtime.md ("The whole arm in one window") and
# scores it in the loop beside the observer threshold baseline: simulated 5-minute training logs
# (--seed 5001..) -> whole-arm profile windows (one per decision point, all 7 joints; causal,
# decision point 10 ms before the window's end) -> ProfileArmDetrendNet (or ProfileArmNet) ->
# cacc-replay on unseen 5-minute logs (--seed 7001..), pooled over them.
#   scripts/measure-arm-model.sh [BUILD_DIR] [OUT.h5]      (defaults: build, arm.h5)
# Environment: TRAIN_LOGS (192), TEST_LOGS (30), EPOCHS (30), NET (profile_arm_detrend |
# profile_arm), P (0.9) and CONFIRM (5): the operating point, SEED (1): the training seed,
# THREADS (2), SENSOR (calibrated | legacy).
# About 45 minutes on 2 cores with the defaults.
set -euo pipefail
# The calibrated sensing model (docs/simulator.md), as the shipped models; SENSOR=legacy gives the
# logs of the docs' legacy rows.
sensor=${SENSOR:-calibrated}
cd "$(dirname "$0")/.."
bin=${1:-build}/bin
out=${2:-arm.h5}
n=${TRAIN_LOGS:-192}
tests=${TEST_LOGS:-30}
net=${NET:-profile_arm_detrend}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for s in $(seq 5001 $((5000 + n))); do "$bin/cacc-simulate" --sensor "$sensor" --seed "$s" --duration 300 --out "$work/train-$s.h5" > /dev/null; done
for s in $(seq 7001 $((7000 + tests))); do "$bin/cacc-simulate" --sensor "$sensor" --seed "$s" --duration 300 --out "$work/test-$s.h5" > /dev/null; done
"$bin/cacc-dataset" --logs "$work"/train-*.h5 --out "$work/train.h5" --representation "$net" \
  --split-by log --test-fraction 0 --max-per-class $((625 * n)) --lead 90 --seed 1
"$bin/cacc-train" --dataset "$work/train.h5" --net "$net" --model "$out" --epochs "${EPOCHS:-30}" \
  --seed "${SEED:-1}" --threads "${THREADS:-2}"
baseline=()
for s in $(seq 5001 $((5000 + (n < 8 ? n : 8)))); do baseline+=("$work/train-$s.h5"); done
for s in $(seq 7001 $((7000 + tests))); do
  "$bin/cacc-replay" --log "$work/test-$s.h5" --model "$out" --collision-probability "${P:-0.9}" \
    --confirm-collision "${CONFIRM:-5}" --baseline-train-logs "${baseline[@]}"
done | tee "$work/replay.txt"
# Pooled over the logs: recall and false alarms per minute from the counts (the baseline's from
# its rates and each log's counts).
awk -F'[= ]' '/^collisions=/ {c += $2; f += $4; a += $6; m += $8; lc = $2; lm = $8}
  /^baseline_collision_recall=/ {bf += $2 * lc}
  /^baseline_false_alarms_per_min=/ {ba += $2 * lm}
  END {printf "pooled collisions=%d recall=%.3f false_alarms_per_min=%.2f minutes=%.1f\n", c, f / c, a / m, m
       printf "pooled baseline recall=%.3f false_alarms_per_min=%.2f\n", bf / c, ba / m}' \
  "$work/replay.txt"
