#!/usr/bin/env bash
# Installs what is missing (Debian packages, the front end's npm packages), then configures and
# builds (Release) into build/. Usage: scripts/build.sh [cmake -D options...]
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/deps.sh
bash scripts/web.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build build -j"$(nproc)"
