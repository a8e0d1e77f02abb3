#!/usr/bin/env bash
# Installs the build tree, exports the installed default model with the installed cacc-export,
# then builds and runs examples/control_loop against the installed package for 3000 ticks (through
# its wipe and its impact); its exit code says whether the impact was found. The optional 4th
# argument bounds the slowest tick in microseconds.
set -euo pipefail
build=$1 src=$2 work=$3
rm -rf "$work"
cmake --install "$build" --prefix "$work/prefix" >/dev/null
"$work/prefix/bin/cacc-export" --model "$work/prefix/share/cacc/default.h5" --out "$work/model.hpp"
cmake -S "$src" -B "$work/b" -DCMAKE_PREFIX_PATH="$work/prefix" -DCACC_MODEL_HEADER="$work/model.hpp" >/dev/null
cmake --build "$work/b" >/dev/null
"$work/b/control_loop" 3000 "${4:-1000}"
