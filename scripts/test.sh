#!/usr/bin/env bash
# The README's test command: dependencies, build, every test.
#   bash scripts/test.sh                      Release build in build/
#   BUILD_DIR=build-asan bash scripts/test.sh -DCACC_SANITIZE=ON
# SKIP_DEPS=1 skips the apt-get step. Tests run in parallel, one per core (each works in its own
# temporary directory; those that build in the build tree hold the lock "build_tree").
set -euo pipefail
cd "$(dirname "$0")/.."
[ "${SKIP_DEPS:-0}" = 1 ] || bash scripts/install-deps.sh
bash scripts/build.sh "$@"
ctest --test-dir "${BUILD_DIR:-build}" --output-on-failure -j"$(nproc)"
