"""The Python package `wrinkles` for pip: its pure-Python files from python/wrinkles/ and the
compiled `wrinkles._wrinkles`, which this project's CMake builds (target wrinkles_python).

    pip install --no-build-isolation .                      # builds in a folder of its own
    WRINKLES_CMAKE_BUILD_DIR=build pip install --no-build-isolation .   # builds in an existing one

With WRINKLES_CMAKE_BUILD_DIR, an already configured build folder is used as it is (only the module's
target is built there), so a developer's or CI's build is not compiled twice. WRINKLES_SETUPTOOLS_DIR
moves setuptools' own files (build/setuptools and python/wrinkles.egg-info by default) elsewhere."""

import glob
import os
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = os.path.dirname(os.path.abspath(__file__))


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build = os.environ.get("WRINKLES_CMAKE_BUILD_DIR") or os.path.join(os.path.abspath(self.build_temp), "cmake")
        build = os.path.abspath(build)
        if not os.path.exists(os.path.join(build, "CMakeCache.txt")):
            subprocess.run(["cmake", "-S", ROOT, "-B", build, "-DCMAKE_BUILD_TYPE=Release", "-DWRINKLES_BUILD_PYTHON=ON",
                            "-DWRINKLES_BUILD_TESTS=OFF", "-DWRINKLES_BUILD_BENCH=OFF", f"-DPython_EXECUTABLE={sys.executable}"],
                           check=True)
        subprocess.run(["cmake", "--build", build, "--target", "wrinkles_python", "-j", str(os.cpu_count() or 2)], check=True)
        built = glob.glob(os.path.join(build, "python", "wrinkles", "_wrinkles*.so"))
        if len(built) != 1:
            raise RuntimeError(f"{build}: expected one compiled module python/wrinkles/_wrinkles*.so, found {built}")
        target = self.get_ext_fullpath(ext.name)
        os.makedirs(os.path.dirname(target), exist_ok=True)
        shutil.copyfile(built[0], target)


SETUPTOOLS_DIR = os.environ.get("WRINKLES_SETUPTOOLS_DIR")
setup(
    options={"build": {"build_base": os.path.join(SETUPTOOLS_DIR, "build") if SETUPTOOLS_DIR else "build/setuptools"},
             "egg_info": {"egg_base": SETUPTOOLS_DIR} if SETUPTOOLS_DIR else {}},
    packages=["wrinkles"],
    package_dir={"": "python"},
    package_data={"wrinkles": ["__init__.pyi", "py.typed"]},
    ext_modules=[Extension("wrinkles._wrinkles", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    zip_safe=False,
)
