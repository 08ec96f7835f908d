#!/usr/bin/python3
"""ctest python.pip_install: the repository installs with pip as a Python user would install it (docs/python.md,
"pip install"), and the installed package works outside the source tree.

In a temporary directory: a virtual environment of this interpreter with --system-site-packages (numpy, h5py and
pip itself from Debian; --without-pip, so no ensurepip), then at the repository root

  pip install --no-build-isolation --no-index .
  pip wheel --no-build-isolation --no-index --no-deps . -w <tmp>/wheels

with RFULAB_CMAKE_BUILD_DIR at this build directory, so setup.py reuses its rfulab_python (checked: setup.py runs
only cmake --build there, which rebuilds nothing in an up-to-date tree), and setuptools' build tree in the temporary
directory (DIST_EXTRA_CONFIG), so nothing is left in the source tree (checked). Then, from the temporary directory
and in isolated mode (python -I: no PYTHONPATH, no script or working directory on sys.path), the package must come
from the venv's site-packages, with the project's version (CMake's PROJECT_VERSION, the argument) as __version__
and as its distribution's version, and a filter must follow a closed-form rotation. The wheel must be
rfulab-<version>-<this interpreter's tag> and hold the extension (the build's bytes) and every python/rfulab/*.py.

usage: check_pip_install.py <version>
Environment (python/tests/CMakeLists.txt): RFULAB_CMAKE_BUILD_DIR (the build directory), RFULAB_SOURCE_DIR.
"""

import glob
import json
import os
import re
import shutil
import subprocess
import sys
import sysconfig
import tempfile
import time
import zipfile

SOURCE_DIR = os.environ.get("RFULAB_SOURCE_DIR",
                            os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
BUILD_DIR = os.environ["RFULAB_CMAKE_BUILD_DIR"]

# What setuptools would leave in the source tree if its build tree were not moved (setup.py's default included).
SOURCE_TREE_LEFTOVERS = ["build-setuptools", "dist", "*.egg-info", "python/*.egg-info", "python/rfulab/_rfulab*",
                         "python/build"]

# Run inside the venv, from the temporary directory: where rfulab comes from, its versions, and a known answer.
# A sensor turning at a constant rate w about z from the level, North-facing pose, with exact readings
# (specific force along z is unchanged by the turn; the field turns by -w t in S): every filter starts at E = W
# by TRIAD and must follow q_WS(t) = [cos(w t / 2), 0, 0, sin(w t / 2)] (test_known_answers.py, in closed form).
PROBE = r"""
import importlib.metadata, json, math, sysconfig
import numpy as np
import rfulab
w, dt, n = 0.7, 0.01, 500
t = np.arange(n) * dt
th = w * t
gyr = np.tile([0.0, 0.0, w], (n, 1))
acc = np.tile([0.0, 0.0, 9.81], (n, 1))
m_W = 50.0 * np.array([0.0, math.cos(math.radians(60)), -math.sin(math.radians(60))])  # [uT]
mag = np.stack([np.cos(th) * m_W[0] + np.sin(th) * m_W[1], -np.sin(th) * m_W[0] + np.cos(th) * m_W[1],
                np.full(n, m_W[2])], axis=1)
q_WS = np.stack([np.cos(th / 2), np.zeros(n), np.zeros(n), np.sin(th / 2)], axis=1)
q_ES = rfulab.estimate_orientation(t, gyr, acc, mag, filter="complementary")
d = np.clip(np.abs(np.sum(q_ES * q_WS, axis=1)), 0.0, 1.0)
print(json.dumps({"purelib": sysconfig.get_path("purelib"), "file": rfulab.__file__,
                  "ext": rfulab._rfulab.__file__, "version": rfulab.__version__,
                  "dist_version": importlib.metadata.version("rfulab"),
                  "max_angle_rad": float(np.max(2 * np.arccos(d)))}))
"""
INTEGRATION_TOL_RAD = 1e-6  # exact readings of a constant rate: only rounding over 500 steps


def leftovers():
    return {p for pattern in SOURCE_TREE_LEFTOVERS for p in glob.glob(os.path.join(SOURCE_DIR, pattern))}


def run(cmd, env, cwd, stderr=False):
    """Runs cmd and returns its stdout (stderr appended where asked); where it fails, prints both and exits."""
    start = time.monotonic()
    r = subprocess.run(cmd, env=env, cwd=cwd, capture_output=True, text=True)
    shown = [c if len(c) < 100 else "<probe>" for c in cmd]
    print(f"$ {' '.join(shown)}  ({time.monotonic() - start:.1f} s, exit {r.returncode})")
    if r.returncode != 0:
        sys.stdout.write(r.stdout)
        sys.stdout.write(r.stderr)
        raise SystemExit(f"failed: {' '.join(cmd)}")
    return r.stdout + r.stderr if stderr else r.stdout


def check(condition, message):
    if not condition:
        raise SystemExit("FAILED: " + message)


def main():
    version = sys.argv[1]  # CMake's PROJECT_VERSION
    ext_name = "_rfulab" + sysconfig.get_config_var("EXT_SUFFIX")
    built_ext = os.path.join(BUILD_DIR, "python", "rfulab", ext_name)
    check(os.path.isfile(built_ext), f"{built_ext} is not built (cmake --build {BUILD_DIR} --target rfulab_python)")
    built_mtime = os.stat(built_ext).st_mtime_ns
    before = leftovers()

    work = tempfile.mkdtemp(prefix="rfulab_pip_")
    try:
        venv = os.path.join(work, "venv")
        subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", "--without-pip", venv], check=True)
        python = os.path.join(venv, "bin", "python")
        config = os.path.join(work, "setuptools.cfg")
        with open(config, "w") as f:
            f.write(f"[build]\nbuild_base = {work}/setuptools\n[egg_info]\negg_base = {work}/setuptools\n")
        env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME", "PIP_REQUIRE_VIRTUALENV")}
        env.update({"RFULAB_CMAKE_BUILD_DIR": BUILD_DIR, "DIST_EXTRA_CONFIG": config, "PIP_NO_CACHE_DIR": "1",
                    "PIP_DISABLE_PIP_VERSION_CHECK": "1", "PIP_NO_INPUT": "1"})

        # -v: setup.py's own lines ("rfulab: cmake ...") say which build directory it configured or built.
        wheels = os.path.join(work, "wheels")
        for cmd in (["install", "--no-build-isolation", "--no-index", "-v", "."],
                    ["wheel", "--no-build-isolation", "--no-index", "--no-deps", "-v", ".", "-w", wheels]):
            log = run([python, "-m", "pip", *cmd], env, SOURCE_DIR, stderr=True)
            steps = [line.strip() for line in log.splitlines() if line.strip().startswith("rfulab: cmake")]
            check(len(steps) == 1 and steps[0].startswith(f"rfulab: cmake --build {BUILD_DIR} "),
                  f"pip {cmd[0]}: setup.py ran {steps}, not only cmake --build {BUILD_DIR}")

        if os.stat(built_ext).st_mtime_ns != built_mtime:  # legitimate, but then ctest ran on a stale build
            print(f"note: {built_ext} was rebuilt: the build directory was not up to date")
        check(leftovers() == before, f"left in the source tree: {sorted(leftovers() - before)}")

        out = run([python, "-I", "-c", PROBE], env, work)
        got = json.loads(out.strip().splitlines()[-1])
        print(json.dumps(got))
        site = os.path.realpath(got["purelib"])
        check(site.startswith(os.path.realpath(venv) + os.sep), f"the venv's site-packages is {site}")
        check(os.path.realpath(got["file"]) == os.path.join(site, "rfulab", "__init__.py"),
              f"rfulab imported from {got['file']}, not from the venv's {site}")
        check(got["version"] == version, f"rfulab.__version__ {got['version']!r}, the project's {version!r}")
        check(got["dist_version"] == version, f"installed distribution's version {got['dist_version']!r}")
        check(got["max_angle_rad"] < INTEGRATION_TOL_RAD, f"filter off the closed form by {got['max_angle_rad']} rad")
        with open(got["ext"], "rb") as a, open(built_ext, "rb") as b:
            check(a.read() == b.read(), f"installed {got['ext']} differs from the build's {built_ext}")

        found = os.listdir(wheels)
        tag = f"cp{sys.version_info.major}{sys.version_info.minor}"
        check(len(found) == 1 and re.fullmatch(rf"rfulab-{re.escape(version)}-{tag}-{tag}-linux_\w+\.whl", found[0]),
              f"wheels: {found}")
        print(f"wheel: {found[0]}")
        with zipfile.ZipFile(os.path.join(wheels, found[0])) as z:
            names = set(z.namelist())
            with z.open(f"rfulab/{ext_name}") as a, open(built_ext, "rb") as b:
                check(a.read() == b.read(), f"the wheel's rfulab/{ext_name} differs from the build's")
            metadata = z.read(f"rfulab-{version}.dist-info/METADATA").decode()
        sources = sorted(os.path.basename(p) for p in glob.glob(os.path.join(SOURCE_DIR, "python", "rfulab", "*.py")))
        missing = [s for s in sources if f"rfulab/{s}" not in names]
        check(not missing, f"the wheel lacks {missing}")
        check(not any("__pycache__" in n for n in names), "the wheel holds __pycache__")
        check(f"\nVersion: {version}\n" in metadata, "the wheel's METADATA has another version")
        print(f"wheel holds rfulab/{ext_name} and {', '.join('rfulab/' + s for s in sources)}")
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
