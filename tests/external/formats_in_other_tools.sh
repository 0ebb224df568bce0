#!/usr/bin/env bash
# The point formats read both ways between cloudcurves and other tools (tests/external/interop.py).
# In the default test suite only Open3D takes part, and only where python3-open3d is installed
# (scripts/deps.sh leaves it out: 64 Debian packages, 315 MB with VTK and OpenMPI); exit 77
# (skipped) with the reason when it is not. scripts/interop.sh installs Open3D, CloudCompare and
# PCL and runs all three.
#   usage: formats_in_other_tools.sh CLOUDCURVES_BINARY SOURCE_DIR [READERS [PCL_HELPER]]
set -euo pipefail
cli=$1
src=$2
readers=${3:-open3d}
helper=${4:-}
command -v /usr/bin/python3 >/dev/null || { echo "SKIP: no /usr/bin/python3"; exit 77; }
exec /usr/bin/python3 "$src/tests/external/interop.py" --cli "$cli" --readers "$readers" ${helper:+--pcl-helper "$helper"}
