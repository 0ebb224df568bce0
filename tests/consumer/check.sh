#!/usr/bin/env bash
# check.sh BUILD_DIR CLI: installs the build into a scratch prefix, builds tests/consumer against
# it out of tree with find_package(cloudcurves), and projects a ray onto a sampled patch with it.
# Proves that the installed headers and package stand alone (no src/, no source tree).
set -euo pipefail
build=$1 cli=$2
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" >/dev/null
# Nothing internal is installed: no header includes a file outside the installed tree.
if grep -rn '#include "' "$work/prefix/include/cloudcurves"; then
  echo "check.sh: an installed header includes a private file" >&2
  exit 1
fi
cp -r "$here" "$work/src"  # out of tree: the copy cannot reach the source tree by a relative path
cmake -S "$work/src" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$work/build" >/dev/null
"$cli" -q sample patch -n 20000 -o "$work/patch.ply"
out=$("$work/build/consumer" "$work/patch.ply" 120 200 50 0 -1 0)
echo "consumer: $out"
case "$out" in
  *converged) ;;
  *) echo "check.sh: expected a converged projection" >&2; exit 1 ;;
esac
