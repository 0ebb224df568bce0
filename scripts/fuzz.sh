#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan + UBSan) and runs each for SECONDS (default 60),
# starting from the seeds in fuzz/corpus/<format>/. New crashers land in fuzz/corpus-work/ ;
# copy them into tests/data/fuzz/<format>/ (the regression test replays that folder) and fix.
# Usage: scripts/fuzz.sh [SECONDS] [TARGET...]     targets: ply pcd xyz off obj mesh json_input server_request
# CI runs every target for a few seconds (.ci/run): a smoke test that the fuzzers build, start
# from their seeds and find nothing quickly; real runs are longer (docs/fuzzing.md).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
targets=("$@")
((${#targets[@]})) || targets=(ply pcd xyz off obj mesh json_input server_request)
bash scripts/deps.sh
CXX=clang++ cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCLOUDCURVES_BUILD_FUZZ=ON \
  -DCLOUDCURVES_BUILD_TESTS=OFF -DCLOUDCURVES_BUILD_BENCH=OFF -DCLOUDCURVES_BUILD_CLI=OFF >/dev/null
for t in "${targets[@]}"; do
  cmake --build build-fuzz -j"$(nproc)" --target "${t}_fuzz"
  work=fuzz/corpus-work/$t
  mkdir -p "$work"
  echo "== ${t}_fuzz for ${seconds} s"
  build-fuzz/fuzz/"${t}_fuzz" "$work" "fuzz/corpus/$t" -max_total_time="$seconds" -max_len=4096 \
    -rss_limit_mb=1024 -timeout=10 -artifact_prefix="$work/" -print_final_stats=1 2>&1 | tail -n 12
done
