#!/usr/bin/env bash
# Configures and builds into ${BUILD_DIR:-build}. Extra CMake arguments pass through.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build}
# Ninja for a new build directory when it is installed: it keeps both cores busy across targets
# (a full Release build here: 569 s against about 630 s with make); an existing one keeps its
# generator.
generator=()
if [ ! -f "$BUILD_DIR/CMakeCache.txt" ] && command -v ninja > /dev/null; then generator=(-G Ninja); fi
cmake -S . -B "$BUILD_DIR" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release "$@"
cmake --build "$BUILD_DIR" -j"$(nproc)"
