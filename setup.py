"""pip install --no-build-isolation .  — builds the gcmap._gcmap extension with CMake (the normal build).

Offline and with Debian's python3-setuptools and pybind11-dev only. Nothing is written into the source tree: the
CMake build, setuptools' build folders and its egg-info go to one temporary folder, removed when the build ends (pip
builds in place). Set GCMAP_CMAKE_BUILD_DIR to an existing configured build tree to reuse it (the tests do), and
GCMAP_SETUP_BUILD_DIR to keep setuptools' folders somewhere for inspection.
"""
import atexit
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = Path(__file__).resolve().parent

if os.environ.get("GCMAP_SETUP_BUILD_DIR"):
    WORK = Path(os.environ["GCMAP_SETUP_BUILD_DIR"])
    WORK.mkdir(parents=True, exist_ok=True)
else:
    WORK = Path(tempfile.mkdtemp(prefix="gcmap-pip-build-"))
    atexit.register(shutil.rmtree, WORK, True)


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build = Path(os.environ.get("GCMAP_CMAKE_BUILD_DIR", WORK / "cmake"))
        if not (build / "CMakeCache.txt").exists():
            subprocess.check_call(["cmake", "-S", str(ROOT), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release",
                                   "-DGCMAP_BUILD_TESTS=OFF", f"-DGCMAP_PYTHON={sys.executable}"])
        subprocess.check_call(["cmake", "--build", str(build), "--target", "_gcmap", "-j", str(os.cpu_count() or 2)])
        built = next((build / "python" / "gcmap").glob("_gcmap*.so"))
        dest = Path(self.get_ext_fullpath(ext.name))
        dest.parent.mkdir(parents=True, exist_ok=True)
        self.copy_file(str(built), str(dest))


setup(
    name="gcmap",
    version="0.1.0",
    description="Graph-constrained surface mapping: atlas graphs, constrained planar maps, registration",
    packages=["gcmap"],
    package_dir={"gcmap": "python/gcmap"},
    ext_modules=[Extension("gcmap._gcmap", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    python_requires=">=3.9",
    install_requires=["numpy"],
    # setuptools' build/ and gcmap.egg-info/ would go into the checkout (build/ is the CMake build tree's name).
    options={"build": {"build_base": str(WORK / "setuptools")}, "egg_info": {"egg_base": str(WORK)}},
)
