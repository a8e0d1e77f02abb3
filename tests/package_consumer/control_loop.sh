#!/usr/bin/env bash
# Installs the build tree, exports the installed default model with the installed cacc-export,
# then builds and runs examples/control_loop against the installed package for 3000 ticks (through
# its wipe and its impact); its exit code says whether the impact was found. The optional 4th
# argument bounds the slowest tick in microseconds. Then once more at a real-time priority.
set -euo pipefail
build=$1 src=$2 work=$3
rm -rf "$work"
cmake --install "$build" --prefix "$work/prefix" >/dev/null
"$work/prefix/bin/cacc-export" --model "$work/prefix/share/cacc/default.h5" --out "$work/model.hpp"
cmake -S "$src" -B "$work/b" -DCMAKE_PREFIX_PATH="$work/prefix" -DCACC_MODEL_HEADER="$work/model.hpp" >/dev/null
cmake --build "$work/b" >/dev/null
"$work/b/control_loop" 3000 "${4:-1000}"
# Again with the loop's thread made real-time (SCHED_FIFO 10, CPU 0, memory locked) where this
# machine gives the right (chrt says), and refused with the missing right named where it does not.
if chrt -f 10 true 2>/dev/null; then
  out=$("$work/b/control_loop" 3000 "${4:-1000}" 10 0)
  echo "$out"
  grep -q "realtime: SCHED_FIFO priority 10, cpu 0, memory locked" <<<"$out"
else
  if out=$("$work/b/control_loop" 3000 "${4:-1000}" 10 0); then
    echo "control_loop got SCHED_FIFO where chrt did not: $out"; exit 1
  fi
  echo "$out"
  grep -qE "SCHED_FIFO priority 10 needs root, CAP_SYS_NICE|memory needs CAP_IPC_LOCK" <<<"$out"
fi
