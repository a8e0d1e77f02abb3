#!/usr/bin/env bash
# Trains a model for thesis images on simulated logs alone (docs/simulator.md, "What it buys"):
# calibrated simulator -> spectrum profiles of the thesis's windows, each joint labelled by what
# it feels (/joint_label) -> ProfileNet -> scored on held-out simulated logs and, when a
# thesis-format dataset is there, on its real Train images (which it never trained on).
#   scripts/make-default-image-model.sh [OUT.h5] [BUILD_DIR]
#   (defaults: default-image.h5, build; LOGS=30 SEED=1 EPOCHS=12 ENSEMBLE=1 THREADS=2
#    THESIS_DATA=../shared/thesis-data SENSOR_PARAMS=P.json for a refitted sensing model)
# cacc-train's default recipe fine-tunes the shipped model on a thesis-format directory
# (docs/models.md, "The default recipe"). ENSEMBLE=5 THREADS=1 makes 5 members instead: better
# alone on the real Train images (0.851 +- 0.010 over seeds 1-3, against 0.840 +- 0.010), worse
# as the recipe's start (leave-pair-out 0.848 against 0.859).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${2:-build}/bin
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
out=${1:-default-image.h5}
logs=${LOGS:-30}
params=()
[ -n "${SENSOR_PARAMS:-}" ] && params=(--sensor-params "$SENSOR_PARAMS")
for s in $(seq 3001 $((3000 + logs))); do
  "$bin/cacc-simulate" --seed "$s" "${params[@]}" --out "$work/log-$s.h5" > /dev/null
done
"$bin/cacc-dataset" --logs "$work"/log-*.h5 --out "$work/profiles.h5" --representation profile \
  --label-by-joint --split-by log --test-fraction 0.2 --max-per-class 4000 --seed 1
"$bin/cacc-train" --dataset "$work/profiles.h5" --net profile --epochs "${EPOCHS:-12}" \
  --seed "${SEED:-1}" --ensemble "${ENSEMBLE:-1}" --threads "${THREADS:-2}" --model "$out" |
  tail -1
rm -f "${out%.h5}".history*.csv "${out%.h5}".history*.png # the training curves are not shipped
"$bin/cacc-evaluate" --model "$out" --dataset "$work/profiles.h5" --split Test \
  --out "$work/eval-sim" | tail -1 | sed 's/^/held-out simulated logs: /'
thesis=${THESIS_DATA:-../shared/thesis-data}
if [ -d "$thesis/Train" ]; then
  "$bin/cacc-evaluate" --model "$out" --dataset "$thesis" --split Train --out "$work/eval-real" |
    tail -1 | sed 's/^/real Train images: /'
fi
echo "model: $out"
