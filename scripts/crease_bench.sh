#!/usr/bin/env bash
# Crease benchmark (docs/crease_benchmark.md): cloudcurves' feature lines on CGAL's CAD meshes,
# beside CGAL's VCM sharp-feature detector.
#
#   bash scripts/crease_bench.sh [crease_bench.py options]
#   bash scripts/crease_bench.sh --parts "fandisk" --densities 200000 --noise 0
#   bash scripts/crease_bench.sh --cloudcurves /tmp/cc-baseline/cloudcurves --json out.json
#   bash scripts/crease_bench.sh --no-vcm --features-args "--axes xyz"
#   bash scripts/crease_bench.sh --no-vcm --view --noise "0 0.0025"   # one-sided scans (open borders)
#
# Installs what is missing with apt-get (libcgal-dev, python3-numpy, python3-scipy), compiles
# bench/creases/vcm_features.cpp into build/crease-bench/ when it is out of date, fetches CGAL's
# meshes with scripts/cgal_data.sh, then runs bench/creases/crease_bench.py with the arguments
# given here. Builds nothing else: cloudcurves itself must be built (bash scripts/build.sh) or
# passed with --cloudcurves.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

missing=()
for pkg in libcgal-dev libeigen3-dev libgmp-dev libmpfr-dev python3-numpy python3-scipy; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q 'install ok installed' || missing+=("$pkg")
done
if [ "${#missing[@]}" -gt 0 ]; then
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  echo "crease_bench: installing ${missing[*]}" >&2
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq "${missing[@]}"
fi

# Debian's python3 (numpy, scipy from apt), not whatever python3 comes first on PATH.
python=/usr/bin/python3

out="$root/build/crease-bench"
mkdir -p "$out"
vcm="$out/vcm_features"
src="$root/bench/creases/vcm_features.cpp"
if [ ! -x "$vcm" ] || [ "$src" -nt "$vcm" ]; then
  echo "crease_bench: compiling $vcm (CGAL is header-only; about a minute)" >&2
  g++ -std=c++17 -O2 -DNDEBUG -DCGAL_EIGEN3_ENABLED -I/usr/include/eigen3 "$src" -o "$vcm.tmp" -lgmp -lmpfr
  mv "$vcm.tmp" "$vcm"
fi

data="$(bash "$root/scripts/cgal_data.sh")"
exec "$python" "$root/bench/creases/crease_bench.py" --vcm "$vcm" --mesh-dir "$data/meshes" "$@"
