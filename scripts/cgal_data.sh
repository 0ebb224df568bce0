#!/usr/bin/env bash
# Fetches the real meshes and point sets that Debian's libcgal-demo package ships (CGAL's data
# folder: fandisk, kitten, ball, ...) into a cache, never into the repository, and prints the
# folder that holds meshes/ and points_3/. Exit status 77 (the "skipped" code the tests use)
# when the package cannot be downloaded.
#   CLOUDCURVES_CGAL_DATA=DIR   cache folder (default: ~/.cache/cloudcurves/cgal-data)
set -euo pipefail
cache="${CLOUDCURVES_CGAL_DATA:-${XDG_CACHE_HOME:-$HOME/.cache}/cloudcurves/cgal-data}"
if [ -f "$cache/data/meshes/fandisk.off" ] && [ -f "$cache/data/points_3/kitten.xyz" ]; then
  echo "$cache/data"
  exit 0
fi
mkdir -p "$cache"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
if ! (cd "$work" && apt-get download libcgal-demo >/dev/null 2>&1); then
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq >/dev/null 2>&1 || true
  if ! (cd "$work" && apt-get download libcgal-demo >/dev/null 2>&1); then
    echo "cgal_data: cannot download Debian's libcgal-demo package" >&2
    exit 77
  fi
fi
dpkg-deb -x "$work"/libcgal-demo_*.deb "$work/pkg"
tar -xzf "$work/pkg/usr/share/doc/libcgal-dev/data.tar.gz" -C "$cache" data/meshes data/points_3
echo "$cache/data"
