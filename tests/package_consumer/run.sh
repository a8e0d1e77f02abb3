#!/usr/bin/env bash
# Installs the build tree into a temporary prefix, then configures, builds and runs the consumer
# with every dependency but those of cacc's core and dsp components disabled.
set -euo pipefail
build=$1 src=$2 work=$3
rm -rf "$work"
cmake --install "$build" --prefix "$work/prefix" >/dev/null
disabled=()
# (Threads is CMake's own module, the system's pthreads: core's batch inference needs it)
for p in HDF5 OpenCV PNG orocos_kdl Eigen3 nlohmann_json; do
  disabled+=("-DCMAKE_DISABLE_FIND_PACKAGE_$p=ON")
done
cmake -S "$src" -B "$work/b" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release \
  "${disabled[@]}" >/dev/null
cmake --build "$work/b" >/dev/null
"$work/b/consumer"
