#!/usr/bin/env bash
# The interop matrix with every reader: every format `cloudcurves convert` writes is read back by
# Open3D (python3-open3d), CloudCompare (its command line, headless) and PCL (libpcl-dev, through
# tests/external/pcl_io.cpp), and every file they write is read here, positions, colours and
# normals exactly (docs/reliability.md, "Interop"). Installs the three from Debian first: over a
# GB of packages, which is why this is not part of scripts/test.sh. Any reader still missing
# afterwards is a failure here, not a skip.
#   usage: scripts/interop.sh
set -euo pipefail
cd "$(dirname "$0")/.."
packages=(python3-open3d cloudcompare libpcl-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "installing: ${missing[*]}" >&2
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
fi
[ -x build/bin/cloudcurves ] || bash scripts/build.sh
cmake --build build -j"$(nproc)" --target cloudcurves_cli
mkdir -p build-interop
if [ ! build-interop/pcl_io -nt tests/external/pcl_io.cpp ]; then
  echo "building the PCL helper" >&2
  g++ -std=c++17 -O1 tests/external/pcl_io.cpp $(pkg-config --cflags --libs pcl_io) -o build-interop/pcl_io
fi
QT_QPA_PLATFORM=offscreen /usr/bin/python3 tests/external/interop.py --cli build/bin/cloudcurves \
  --readers open3d,cloudcompare,pcl --pcl-helper build-interop/pcl_io | tee build-interop/matrix.txt
status=${PIPESTATUS[0]}
grep -q '^SKIP' build-interop/matrix.txt && { echo "interop.sh: a reader is missing after installing it" >&2; exit 1; }
exit "$status"
