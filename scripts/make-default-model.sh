#!/usr/bin/env bash
# Reproduces models/default.h5 (docs/default-model.md): the whole-arm real-time detector with its
# operating point.
#   1. simulated 5-minute logs of the calibrated sensing model: training (--seed 5001..),
#      validation (--seed 8001..8030) and test (--seed 7001..7030);
#   2. whole-arm detrended profile windows of the training logs (causal: decision point 10 ms
#      before the window's end) -> ProfileArmDetrendNet trained by cacc-train, once per training
#      seed (SEEDS);
#   3. hard-example mining, per seed: cacc-mine lists the windows the trained network gets wrong
#      in the first MINE_LOGS training logs (false alarms at p >= 0.9, missed collisions),
#      cacc-dataset --hard-examples cuts the same windows with those added 5 times, and
#      cacc-train --init continues from the trained network for 3 epochs at a learning rate of
#      3e-4 (Adam's default: 1e-3);
#   4. cacc-ensemble joins the seeds' networks into one model (their mean probabilities);
#   5. cacc-calibrate on the validation logs: the operating point with the highest recall at no
#      more than 0.5 false alarms a minute and a median delay of 10 ms, written into the model;
#   6. every test log through the real-time loop at the operating point the model carries
#      (cacc-predict --loop; cacc-replay --log LOG --model OUT gives the same lines), pooled over
#      the logs, and the observer threshold baseline beside it (cacc-replay).
#   scripts/make-default-model.sh [BUILD_DIR] [OUT.h5]      (defaults: build, models/default.h5)
# Environment: SEEDS ("1 2 3 4 5"; one seed gives a single network, no ensemble), TRAIN_LOGS (192),
# MINE_LOGS (16; 0: no mining), VAL_LOGS (30), TEST_LOGS (30), EPOCHS (30), THREADS (2), SENSOR
# (calibrated | legacy), MAX_FA (0.5), MAX_DELAY (10), BASELINE (1), WORK (a directory that keeps
# the logs and models between runs; default: a temporary one; a trained or mined model found
# there is not made again). About 4 hours on 2 cores with the defaults (each seed's training
# about 40 minutes, its mining and fine-tuning 6).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-build}/bin
out=${2:-models/default.h5}
n=${TRAIN_LOGS:-192}
vals=${VAL_LOGS:-30}
tests=${TEST_LOGS:-30}
sensor=${SENSOR:-calibrated}
if [ -n "${WORK:-}" ]; then
  work=$WORK
  mkdir -p "$work"
else
  work=$(mktemp -d)
  trap 'rm -rf "$work"' EXIT
fi
stamp() { echo "== $(date +%H:%M:%S) $*" >&2; }
simulate() { # seed file
  [ -f "$2" ] || "$bin/cacc-simulate" --sensor "$sensor" --seed "$1" --duration 300 --out "$2" > /dev/null
}
stamp "simulating $n training, $vals validation and $tests test logs ($sensor sensing)"
for s in $(seq 5001 $((5000 + n))); do simulate "$s" "$work/train-$s.h5"; done
val=()
for s in $(seq 8001 $((8000 + vals))); do
  simulate "$s" "$work/val-$s.h5"
  val+=("$work/val-$s.h5")
done
for s in $(seq 7001 $((7000 + tests))); do simulate "$s" "$work/test-$s.h5"; done
train=()
for s in $(seq 5001 $((5000 + n))); do train+=("$work/train-$s.h5"); done
# The windows, cut the same way with and without the hard examples.
windows=(--logs "${train[@]}" --representation profile_arm_detrend --split-by log
  --test-fraction 0 --max-per-class $((625 * n)) --lead 90 --seed 1)
if [ ! -f "$work/train-$n.tensors.h5" ]; then
  stamp "whole-arm windows"
  "$bin/cacc-dataset" "${windows[@]}" --out "$work/train-$n.tensors.h5"
fi
seeds=(${SEEDS:-1 2 3 4 5})
mines=${MINE_LOGS:-16}
mined=()
for seed in "${seeds[@]}"; do
  if [ ! -f "$work/trained-$seed.h5" ]; then
    stamp "training, seed $seed"
    "$bin/cacc-train" --dataset "$work/train-$n.tensors.h5" --net profile_arm_detrend \
      --model "$work/trained-$seed.h5" --epochs "${EPOCHS:-30}" --seed "$seed" \
      --threads "${THREADS:-2}"
  fi
  if [ "$mines" = 0 ]; then
    mined+=("$work/trained-$seed.h5")
    continue
  fi
  if [ ! -f "$work/mined-$seed.h5" ]; then
    stamp "mining the first $mines training logs, seed $seed"
    "$bin/cacc-mine" --model "$work/trained-$seed.h5" --logs "${train[@]:0:$mines}" \
      --out "$work/hard-$seed.csv" | tail -n 1
    "$bin/cacc-dataset" "${windows[@]}" --out "$work/mined-$seed.tensors.h5" \
      --hard-examples "$work/hard-$seed.csv" --hard-repeat 5 > /dev/null
    stamp "training on the mined windows, seed $seed"
    "$bin/cacc-train" --dataset "$work/mined-$seed.tensors.h5" --net profile_arm_detrend \
      --init "$work/trained-$seed.h5" --model "$work/mined-$seed.h5" --epochs 3 \
      --learning-rate 3e-4 --seed "$seed" --threads "${THREADS:-2}"
    rm -f "$work/mined-$seed.tensors.h5"
  fi
  mined+=("$work/mined-$seed.h5")
done
tag=$(IFS=-; echo "${seeds[*]}") # names the outputs: 1-2-3-4-5
model=${mined[0]}
if [ "${#mined[@]}" -gt 1 ]; then
  "$bin/cacc-ensemble" --models "${mined[@]}" --out "$work/ensemble-$tag.h5"
  model=$work/ensemble-$tag.h5
fi
stamp "calibrating on the validation logs"
"$bin/cacc-calibrate" --model "$model" --logs "${val[@]}" --out "$out" \
  --max-false-alarms-per-min "${MAX_FA:-0.5}" --max-delay-ms "${MAX_DELAY:-10}" \
  --plot "$work/calibration-$tag.png" | tee "$work/calibration-$tag.txt"
stamp "scoring on the test logs"
mkdir -p "$work/score-$tag"
# The network: cacc-predict's loop at the model's operating point (its printed lines are
# cacc-replay's; events.csv gives every collision's delay, for pooling).
for s in $(seq 7001 $((7000 + tests))); do
  "$bin/cacc-predict" --model "$out" --input "$work/test-$s.h5" --loop \
    --output "$work/score-$tag/$s" > "$work/score-$tag/$s.txt"
done
# Pooled over the logs: recall and false alarms a minute from the counts, the delays' median and
# p95 over every found collision of every log.
cat "$work/score-$tag"/*.txt | awk -F'[= ]' '/^collisions=/ {c += $2; f += $4; a += $6; m += $8}
  END {printf "pooled collisions=%d found=%d recall=%.4f false_alarms=%d false_alarms_per_min=%.3f minutes=%.1f\n", c, f, f / c, a, a / m, m}' \
  | tee "$work/pooled-$tag.txt"
cat "$work/score-$tag"/*/events.csv | awk -F';' '$1 == "collision" && $4 == 1 {print $5}' | sort -n \
  | awk '{d[NR] = $1} END {printf "pooled delay_ms median=%s p95=%s (%d found)\n", d[int(NR * 0.5) + 1], d[int(NR * 0.95) + 1], NR}' \
  | tee -a "$work/pooled-$tag.txt"
# The observer threshold baseline in the same loop, fitted on 8 training logs (BASELINE=0: not).
if [ "${BASELINE:-1}" = 1 ]; then
  baseline=()
  for s in $(seq 5001 $((5000 + (n < 8 ? n : 8)))); do baseline+=("$work/train-$s.h5"); done
  for s in $(seq 7001 $((7000 + tests))); do
    "$bin/cacc-replay" --log "$work/test-$s.h5" --model "$out" --baseline-train-logs "${baseline[@]}"
  done > "$work/replay-$tag.txt"
  awk -F'[= ]' '/^collisions=/ {lc = $2; lm = $8; c += $2; m += $8}
    /^baseline_collision_recall=/ {bf += $2 * lc}
    /^baseline_false_alarms_per_min=/ {ba += $2 * lm}
    END {printf "pooled baseline recall=%.3f false_alarms_per_min=%.2f\n", bf / c, ba / m}' \
    "$work/replay-$tag.txt" | tee -a "$work/pooled-$tag.txt"
fi
stamp "wrote $out"
