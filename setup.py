"""pip install . / pip wheel . of the rfulab Python package (docs/python.md, "pip install").

The metadata is in pyproject.toml; this file adds what pyproject.toml cannot say in setuptools 66 (Debian 12),
or says only as a beta ([tool.setuptools]): the version, read from the project's one source (CMakeLists.txt,
``project(rfulab VERSION ...)``), the package's folder, and the extension ``rfulab._rfulab``, built by the
project's own CMake (python/CMakeLists.txt assembles the package in ``<build>/python/rfulab``; that directory is
copied into the wheel as it is).

Environment:
  RFULAB_CMAKE_BUILD_DIR       a CMake build directory to build in; one already configured (CMakeCache.txt) is used
                               as it is, incrementally: nothing up to date is rebuilt. Default: ``cmake/`` under
                               setuptools' build temp, configured Release without the test suite.
  CMAKE_BUILD_PARALLEL_LEVEL   parallel build jobs (default: the CPUs this process may use; ``build_ext -j N`` wins).

setuptools' own build tree (``build_base``) is ``build-setuptools/`` at the repository root, not ``build/`` (the
CMake preset's build directory); the ``rfulab.egg-info`` goes there too. A setup.cfg or the file named by
DIST_EXTRA_CONFIG may set ``[build] build_base`` and ``[egg_info] egg_base`` elsewhere.
"""

import os
import re
import shutil
import subprocess
import sys
import sysconfig

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext
from setuptools.command.egg_info import egg_info
from setuptools.errors import SetupError

ROOT = os.path.dirname(os.path.abspath(__file__))
BUILD_BASE = os.path.join(ROOT, "build-setuptools")


def project_version():
    """The version in CMakeLists.txt's project() call, the one CMake writes into rfulab/version.h."""
    with open(os.path.join(ROOT, "CMakeLists.txt"), encoding="utf-8") as f:
        m = re.search(r"^\s*project\(\s*rfulab\s+VERSION\s+([0-9][0-9.]*)", f.read(), re.MULTILINE)
    if not m:
        raise SetupError("CMakeLists.txt: no 'project(rfulab VERSION x.y.z ...)' to take the version from")
    return m.group(1)


def read_cache(build_dir):
    """CMakeCache.txt's entries {name: value}, or None where the directory is not configured."""
    path = os.path.join(build_dir, "CMakeCache.txt")
    if not os.path.isfile(path):
        return None
    entries = {}
    with open(path, encoding="utf-8", errors="replace") as f:
        for line in f:
            m = re.match(r"^([A-Za-z_][A-Za-z0-9_.+-]*):[A-Z]+=(.*)$", line.rstrip("\n"))
            if m:
                entries[m.group(1)] = m.group(2)
    return entries


def parallel_jobs(option):
    if option:
        return str(option)
    if os.environ.get("CMAKE_BUILD_PARALLEL_LEVEL"):
        return os.environ["CMAKE_BUILD_PARALLEL_LEVEL"]
    return str(len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1))


def run(cmd):
    print("rfulab: " + " ".join(cmd), flush=True)
    if subprocess.run(cmd).returncode != 0:
        raise SetupError("rfulab: failed (its output above): " + " ".join(cmd))


class CMakeBuild(build_ext):
    """Builds rfulab._rfulab with the project's CMake (target rfulab_python) and copies <build>/python/rfulab."""

    def run(self):
        if self.inplace or getattr(self, "editable_mode", False):
            raise SetupError("rfulab: editable installs are not supported; build with CMake and use "
                             "PYTHONPATH=<build>/python (docs/python.md)")
        super().run()

    def build_extension(self, ext):
        version = project_version()
        build_dir = os.path.abspath(os.environ.get("RFULAB_CMAKE_BUILD_DIR")
                                    or os.path.join(self.build_temp, "cmake"))
        cache = read_cache(build_dir)
        if cache is None:
            os.makedirs(build_dir, exist_ok=True)
            # The interpreter itself, not a virtual environment's link to it: the build outlives the venv.
            python = os.path.realpath(sys.executable)
            run(["cmake", "-S", ROOT, "-B", build_dir, "-DCMAKE_BUILD_TYPE=Release",
                 "-DPython3_EXECUTABLE=" + python, "-DRFULAB_PYTHON=ON",
                 "-DRFULAB_BUILD_TESTS=OFF", "-DRFULAB_SYSTEM_TESTS=OFF"])
        else:
            source = cache.get("CMAKE_HOME_DIRECTORY", "")
            if os.path.realpath(source) != os.path.realpath(ROOT):
                raise SetupError(f"RFULAB_CMAKE_BUILD_DIR={build_dir}: a build of {source!r}, not of {ROOT}")
            if cache.get("RFULAB_PYTHON", "ON").upper() in ("OFF", "0", "FALSE", "NO"):
                raise SetupError(f"RFULAB_CMAKE_BUILD_DIR={build_dir}: configured with RFULAB_PYTHON=OFF")
        run(["cmake", "--build", build_dir, "--config", "Release", "--target", "rfulab_python",
             "--parallel", parallel_jobs(self.parallel)])

        # The build must be of this version and for this interpreter (pybind11 names the file with its ABI).
        with open(os.path.join(build_dir, "generated", "rfulab", "version.h"), encoding="utf-8") as f:
            m = re.search(r'kVersion = "([^"]*)"', f.read())
        if not m or m.group(1) != version:
            raise SetupError(f"{build_dir}: rfulab/version.h says {m and m.group(1)!r}, CMakeLists.txt {version!r}")
        package_dir = os.path.join(build_dir, "python", "rfulab")
        ext_path = self.get_ext_fullpath(ext.name)
        ext_file = os.path.basename(ext_path)
        if not os.path.isfile(os.path.join(package_dir, ext_file)):
            built = sorted(f for f in os.listdir(package_dir) if f.startswith("_rfulab"))
            raise SetupError(f"{package_dir}: no {ext_file} for {sys.executable} "
                             f"(EXT_SUFFIX {sysconfig.get_config_var('EXT_SUFFIX')}); found {built}: the build is "
                             f"for {cache and cache.get('Python3_EXECUTABLE')!r}")
        target = os.path.dirname(ext_path)
        shutil.copytree(package_dir, target, dirs_exist_ok=True, ignore=shutil.ignore_patterns("__pycache__"))


class EggInfo(egg_info):
    """rfulab.egg-info beside setuptools' build tree, not in the source tree (the directory must exist)."""

    def finalize_options(self):
        if self.egg_base:
            os.makedirs(self.egg_base, exist_ok=True)
        super().finalize_options()


setup(
    version=project_version(),
    packages=["rfulab"],  # python/rfulab/*.py; the build's copy of them comes with the extension
    package_dir={"rfulab": "python/rfulab"},
    ext_modules=[Extension("rfulab._rfulab", sources=[])],
    cmdclass={"build_ext": CMakeBuild, "egg_info": EggInfo},
    options={"build": {"build_base": BUILD_BASE}, "egg_info": {"egg_base": BUILD_BASE}},
)
