#!/usr/bin/env bash
# Builds everything and runs the whole test suite (CTest + GoogleTest).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh -DCLOUDCURVES_BUILD_TESTS=ON -DCLOUDCURVES_BUILD_BENCH=ON
ctest --test-dir build --output-on-failure -j"$(nproc)"
