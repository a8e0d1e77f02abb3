#!/usr/bin/env bash
# The libFuzzer targets (docs/reliability.md): built with clang in build-fuzz/, each run by CTest
# for CACC_FUZZ_RUNS inputs (3000; the same inputs every run). For a longer search of one
# target, after this script:
#   build-fuzz/bin/fuzz_log_file -max_total_time=600 build-fuzz/tests/fuzz/corpus/log_file/new \
#     build-fuzz/tests/fuzz/corpus/log_file/seed
#   bash scripts/fuzz.sh [CMAKE_ARGS...]     e.g. -DCACC_FUZZ_RUNS=100000
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${FUZZ_BUILD_DIR:-build-fuzz}
generator=()
if [ ! -f "$dir/CMakeCache.txt" ] && command -v ninja > /dev/null; then generator=(-G Ninja); fi
cmake -S . -B "$dir" "${generator[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DCACC_BUILD_APPS=OFF -DCACC_BUILD_GENERATORS=OFF -DCACC_BUILD_TESTS=OFF \
  -DCACC_BUILD_BENCH=OFF -DCACC_BUILD_FUZZ=ON "$@"
cmake --build "$dir" -j"$(nproc)"
ctest --test-dir "$dir" --output-on-failure -j"$(nproc)"
