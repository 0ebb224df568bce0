#!/usr/bin/env bash
# Installs the Debian packages the build and tests need, when any is missing. Safe to rerun.
# The web app needs cpp-httplib (the server) and chromium (its browser tests); node and npm come
# from Debian only where no node is installed (Debian 12's node 18 is enough: scripts/web.sh).
set -euo pipefail
packages=(build-essential cmake g++ clang libclang-rt-14-dev pkg-config
  libeigen3-dev libnanoflann-dev libcli11-dev nlohmann-json3-dev liblzf-dev zlib1g-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  python3-ezdxf librsvg2-bin  # independent readers the tests check our DXF and SVG with
  libcpp-httplib-dev chromium
  python3-dev python3-venv python3-setuptools python3-wheel python3-pybind11 pybind11-dev  # the Python package
  python3-numpy python3-pytest
  python3-scipy)  # the crease benchmark's tools, which the Python tests check on a box
command -v node >/dev/null || packages+=(nodejs)
command -v npm >/dev/null || packages+=(npm)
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
