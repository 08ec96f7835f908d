"""Shared fixtures of the rfulab Python tests (docs/python.md, "Tests").

Environment (set by ctest, python/tests/CMakeLists.txt): PYTHONPATH=<build>/python, RFULAB_BINARY (the CLI)
and RFULAB_SOURCE_DIR. The small walking dataset is generated once per session, by the CLI.
"""

import os
import subprocess

import numpy as np
import pytest

SOURCE_DIR = os.environ.get("RFULAB_SOURCE_DIR",
                            os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
RFULAB = os.environ.get("RFULAB_BINARY", os.path.join(SOURCE_DIR, "build", "rfulab"))


def tiny_walking_scenario(path):
    """simgen/scenarios/quick_walking.yaml shortened to a few seconds per phase (seconds to generate)."""
    text = open(os.path.join(SOURCE_DIR, "simgen", "scenarios", "quick_walking.yaml")).read()
    for old, new in [("duration_s: 20", "duration_s: 6"), ("static_s: 3", "static_s: 1.5"),
                     ("functional_s: 8", "functional_s: 4"), ("hip_abduction_s: 6", "hip_abduction_s: 3")]:
        assert old in text, old
        text = text.replace(old, new)
    with open(path, "w") as f:
        f.write(text)
    return path


def run_cli(*args):
    """The CLI's (exit status, stdout, stderr)."""
    r = subprocess.run([RFULAB, *map(str, args)], capture_output=True, text=True)
    return r.returncode, r.stdout, r.stderr


@pytest.fixture(scope="session")
def work(tmp_path_factory):
    return tmp_path_factory.mktemp("rfulab_python")


@pytest.fixture(scope="session")
def scenario(work):
    return tiny_walking_scenario(str(work / "tiny_walking.yaml"))


@pytest.fixture(scope="session")
def cli_dataset(work, scenario):
    out = work / "cli_dataset"
    rc, _, err = run_cli("generate", scenario, "--out", out)
    assert rc == 0, err
    return str(out)


# Quaternion helpers of the tests' own (numpy, Hamilton, [w, x, y, z]): the independent side of the checks.
def qmul(a, b):
    a, b = np.broadcast_arrays(np.asarray(a, float), np.asarray(b, float))
    w1, x1, y1, z1 = np.moveaxis(a, -1, 0)
    w2, x2, y2, z2 = np.moveaxis(b, -1, 0)
    return np.stack([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2], axis=-1)


def qconj(q):
    q = np.asarray(q, float)
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def qrot(q, v):
    v = np.asarray(v, float)
    pure = np.concatenate([np.zeros(v.shape[:-1] + (1,)), v], axis=-1)
    return qmul(qmul(q, pure), qconj(q))[..., 1:]


def qaxis(axis, angle):
    """Rotation by `angle` [rad] (scalar or (N,)) about the unit vector `axis`."""
    angle = np.asarray(angle, float)[..., None]
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    return np.concatenate([np.cos(angle / 2), np.sin(angle / 2) * axis], axis=-1)


def qangle(q1, q2):
    """Angle between orientations [rad], sign-aware."""
    d = np.abs(np.sum(np.asarray(q1) * np.asarray(q2), axis=-1))
    return 2 * np.arccos(np.clip(d, 0.0, 1.0))


def require_csv_trials(dataset):
    """Skips a test that reads or edits a dataset's CSV files where the dataset is stored otherwise (HDF5)."""
    trials = os.path.join(dataset, "trials")
    if not os.path.isdir(trials) or not any(f.endswith(".csv") for _, _, fs in os.walk(trials) for f in fs):
        pytest.skip("the dataset's trials are not stored as CSV files")
