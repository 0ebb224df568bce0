#!/usr/bin/env bash
# Installs the web front end's npm packages (three, esbuild, playwright-core) into
# apps/server/web/node_modules from the committed package-lock.json, when they are missing or
# stale. The C++ build bundles and embeds the front end when they are there. They run on Debian
# 12's own node 18 (playwright-core is held at the last release that supports node 18, and drives
# Debian's chromium). Nothing else needs them: without node or npm, or when the npm registry
# cannot be reached, this says so and exits 0, and the program builds all the same and serves a
# "front end not built" page that says how to build it (except under CI=true, where it fails).
set -euo pipefail
cd "$(dirname "$0")/../apps/server/web"
without() {
  echo "web.sh: $1: the front end will not be built; the program and the API work without it" >&2
  echo "web.sh: to add it later: bash scripts/web.sh && cmake --build build" >&2
  [ -z "${CI:-}" ] || exit 1
  exit 0
}
if ! command -v npm >/dev/null || ! command -v node >/dev/null; then
  without "node/npm not found (scripts/deps.sh installs Debian's)"
fi
major=$(node -p 'process.versions.node.split(".")[0]')
if ((major < 18)); then
  echo "web.sh: warning: node $(node --version) is older than 18, which esbuild and playwright-core need" >&2
fi
stamp=node_modules/.cloudcurves-lock.sha256
want=$(sha256sum package-lock.json | cut -d' ' -f1)
if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ] && [ -d node_modules/three ]; then
  exit 0
fi
echo "web.sh: npm ci in apps/server/web" >&2
# Few, short retries: an unreachable registry should cost a minute, not npm's default ten.
log=$(mktemp)
trap 'rm -f "$log"' EXIT
if ! npm ci --no-audit --no-fund --loglevel=error \
    --fetch-retries="${npm_config_fetch_retries:-1}" \
    --fetch-retry-mintimeout="${npm_config_fetch_retry_mintimeout:-2000}" \
    --fetch-retry-maxtimeout="${npm_config_fetch_retry_maxtimeout:-10000}" \
    --fetch-timeout="${npm_config_fetch_timeout:-120000}" 2>"$log" >&2; then
  grep -m3 -E 'npm (ERR!|error) (code|errno|[A-Za-z]*Error)' "$log" >&2 || tail -n 5 "$log" >&2
  rm -rf node_modules  # a partial install would make the build try (and fail) to bundle
  without "npm ci failed (is the npm registry reachable?)"
fi
echo "$want" >"$stamp"
