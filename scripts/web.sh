#!/usr/bin/env bash
# Installs the web front end's npm packages (three, esbuild, playwright-core) into
# apps/server/web/node_modules from the committed package-lock.json, when they are missing or
# stale. The C++ build bundles and embeds the front end when they are there. Without npm this
# says so and exits 0 (the program then serves a "front end not built" page), except under CI.
set -euo pipefail
cd "$(dirname "$0")/../apps/server/web"
if ! command -v npm >/dev/null || ! command -v node >/dev/null; then
  echo "web.sh: node/npm not found: the front end will not be built (scripts/deps.sh installs them)" >&2
  [ -z "${CI:-}" ] || exit 1
  exit 0
fi
major=$(node -p 'process.versions.node.split(".")[0]')
if ((major < 20)); then
  echo "web.sh: warning: node $(node --version) is older than 20, which playwright-core needs for the browser tests" >&2
fi
stamp=node_modules/.cloudcurves-lock.sha256
want=$(sha256sum package-lock.json | cut -d' ' -f1)
if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ] && [ -d node_modules/three ]; then
  exit 0
fi
echo "web.sh: npm ci in apps/server/web" >&2
npm ci --no-audit --no-fund --loglevel=error >&2
echo "$want" >"$stamp"
