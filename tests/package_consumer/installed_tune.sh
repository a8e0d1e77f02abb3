#!/usr/bin/env bash
# cacc-tune from an install prefix: installs the build tree into a temporary prefix (chosen now,
# at install time) and runs a one-trial search with the installed programs only. The candidate
# compiles from the installed trial source, headers and library (share/cacc/tune/toolchain.txt).
set -euo pipefail
build=$1 work=$2 src=$3
rm -rf "$work"
mkdir -p "$work"
cmake --install "$build" --prefix "$work/prefix" >/dev/null
# what the installed cacc-tune compiles with names nothing in the source or build tree
if grep -n -e "$src" -e "$(realpath "$build")" "$work/prefix/share/cacc/tune/toolchain.txt"; then
  echo "the installed toolchain names the source or build tree" >&2
  exit 1
fi
bin=$work/prefix/bin
for s in 1 2; do "$bin/cacc-simulate" --seed "$s" --duration 20 --out "$work/s$s.h5" >/dev/null; done
# the installed programs take the installed default model, not the build tree's
"$bin/cacc-predict" --input "$work/s1.h5" --output "$work/pred" >"$work/pred.txt"
if ! grep -q "^model: $(realpath "$work")/prefix/share/cacc/default.h5 " "$work/pred.txt"; then
  echo "the installed cacc-predict did not take the installed default model:" >&2
  cat "$work/pred.txt" >&2
  exit 1
fi
"$bin/cacc-dataset" --logs "$work/s1.h5" "$work/s2.h5" --joints 2 --stride 20 --max-per-class 40 \
  --test-fraction 0 --out "$work/ds.h5" >/dev/null
cat >"$work/space.json" <<'JSON'
{"parameters": [
  {"name": "filters", "role": "shape", "values": [4], "default": 4},
  {"name": "units", "role": "shape", "values": [8], "default": 8},
  {"name": "learning_rate", "flag": "--learning-rate", "values": [0.001], "default": 0.001}]}
JSON
env -u CACC_TUNE_TOOLCHAIN "$bin/cacc-tune" --dataset "$work/ds.h5" --space "$work/space.json" \
  --max-trials 1 --max-epochs 1 --work-dir "$work/w"
test -x "$work"/w/cache/*/cacc-trial
echo "installed cacc-tune: search completed"
