"""Builds the Python package cloudcurves: CMake builds the library and the module cloudcurves._core
(CLOUDCURVES_BUILD_PYTHON), which is then copied into the package. Nothing comes from PyPI when
pip runs with --no-build-isolation: setuptools, wheel, pybind11 and cmake are Debian's.

Environment: CLOUDCURVES_BUILD_DIR picks the CMake build folder (default build/pip, kept between
installs so a second install only relinks); CMAKE_BUILD_PARALLEL_LEVEL the parallel jobs."""
import os
import shutil
import subprocess
import sys
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = Path(__file__).resolve().parent


def _pybind11_dir():
    try:
        import pybind11  # python3-pybind11 (Debian) or pybind11 from PyPI

        return pybind11.get_cmake_dir()
    except ImportError:
        return None  # pybind11-dev: /usr/lib/cmake/pybind11, found by CMake itself


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build_dir = Path(os.environ.get("CLOUDCURVES_BUILD_DIR", ROOT / "build" / "pip"))
        if not build_dir.is_absolute():
            build_dir = ROOT / build_dir
        args = ["cmake", "-S", str(ROOT), "-B", str(build_dir), "-DCLOUDCURVES_BUILD_PYTHON=ON",
                f"-DPython3_EXECUTABLE={sys.executable}"]
        if not (build_dir / "CMakeCache.txt").exists():
            # A folder of its own: the library and the module only. An existing folder (scripts/test.sh
            # passes build/) keeps its other targets and only gains the module.
            args += ["-DCMAKE_BUILD_TYPE=Release", "-DCLOUDCURVES_BUILD_CLI=OFF", "-DCLOUDCURVES_BUILD_SERVER=OFF",
                     "-DCLOUDCURVES_BUILD_TESTS=OFF", "-DCLOUDCURVES_BUILD_BENCH=OFF"]
        pybind11_dir = _pybind11_dir()
        if pybind11_dir:
            args.append(f"-Dpybind11_DIR={pybind11_dir}")
        subprocess.check_call(args)
        jobs = os.environ.get("CMAKE_BUILD_PARALLEL_LEVEL", str(os.cpu_count() or 1))
        subprocess.check_call(["cmake", "--build", str(build_dir), "--target", "cloudcurves_python", "-j", jobs])
        built = [p for p in (build_dir / "python").iterdir() if p.name.startswith("_core.") and p.suffix in (".so", ".pyd")]
        if not built:
            raise RuntimeError(f"setup.py: no _core module in {build_dir / 'python'}")
        target = Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(built[0], target)


setup(
    ext_modules=[Extension("cloudcurves._core", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
)
