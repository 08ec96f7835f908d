"""rfulab.generate / estimate / score / load_dataset against the CLI's files and an independent CSV reader."""

import csv
import filecmp
import json
import os

import numpy as np
import pytest

import rfulab
from conftest import require_csv_trials, run_cli

METHODS = ["none", "static", "yi2021"]
NORMALISE_ROUNDING = 4e-16  # a unit quaternion normalised once more moves by an ulp or two


def tree(root):
    """Relative paths of every file below `root`, sorted."""
    return sorted(os.path.relpath(os.path.join(d, f), root) for d, _, fs in os.walk(root) for f in fs)


def assert_same_files(a, b, skip=()):
    fa, fb = tree(a), tree(b)
    assert fa == fb
    for rel in fa:
        if rel in skip:
            continue
        assert filecmp.cmp(os.path.join(a, rel), os.path.join(b, rel), shallow=False), rel


def read_csv_columns(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], np.array([[float(x) for x in r] for r in rows[1:]])
    return {name: body[:, i] for i, name in enumerate(header)}


@pytest.fixture(scope="session")
def py_dataset(work, scenario):
    out = str(work / "py_dataset")
    assert rfulab.generate(scenario, out) == out
    return out


@pytest.fixture(scope="session")
def cli_estimates(work, cli_dataset):
    out = work / "cli_estimates"
    rc, _, err = run_cli("estimate", cli_dataset, "--out", out, "--methods", ",".join(METHODS))
    assert rc == 0, err
    return str(out)


@pytest.fixture(scope="session")
def py_estimates(work, cli_dataset):
    out = str(work / "py_estimates")
    rfulab.estimate(cli_dataset, out, filter="complementary", methods=METHODS)
    return out


def test_generate_writes_the_cli_dataset(cli_dataset, py_dataset):
    # Same scenario, same seed: the same bytes (the manifest names no output path).
    assert_same_files(cli_dataset, py_dataset)


def test_load_dataset_matches_the_files(cli_dataset):
    require_csv_trials(cli_dataset)
    d = rfulab.load_dataset(cli_dataset)
    with open(os.path.join(cli_dataset, "manifest.json")) as f:
        manifest = json.load(f)
    assert d["manifest"] == manifest
    assert list(d["trials"]) == [t["id"] for t in manifest["trials"]]
    for tid, trial in d["trials"].items():
        tdir = os.path.join(cli_dataset, "trials", tid)
        for imu in manifest["imus"]:
            name = imu["name"] if isinstance(imu, dict) else imu
            want = read_csv_columns(os.path.join(tdir, name + ".csv"))
            got = trial["imu"][name]
            assert set(want) <= set(got)
            for col, values in want.items():
                np.testing.assert_array_equal(got[col], values, err_msg=f"{tid}/{name}.csv {col}")
            truth = read_csv_columns(os.path.join(tdir, "truth_" + name + ".csv"))
            for col, values in truth.items():
                np.testing.assert_array_equal(trial["truth"][name][col], values)
        angles = read_csv_columns(os.path.join(tdir, "angles.csv"))
        assert set(trial["angles"]) == set(angles)
        for col, values in angles.items():
            np.testing.assert_array_equal(trial["angles"][col], values)
        with open(os.path.join(tdir, "phases.csv"), newline="") as f:
            phases = list(csv.DictReader(f))
        assert [p["label"] for p in trial["phases"]] == [p["phase"] for p in phases]
    one = rfulab.load_dataset(cli_dataset, trials=[manifest["trials"][-1]["id"]])
    assert list(one["trials"]) == [manifest["trials"][-1]["id"]]


def test_estimate_writes_the_cli_estimates(cli_estimates, py_estimates):
    assert_same_files(cli_estimates, py_estimates, skip=("manifest.json",))
    with open(os.path.join(cli_estimates, "manifest.json")) as a, open(os.path.join(py_estimates, "manifest.json")) as b:
        assert json.load(a) == json.load(b)


def test_load_estimates_matches_the_files(cli_estimates):
    e = rfulab.load_estimates(cli_estimates)
    assert e["manifest"]["methods"] == METHODS
    for tid, trial in e["trials"].items():
        tdir = os.path.join(cli_estimates, tid)
        csvs = sorted(f[:-4] for f in os.listdir(tdir) if f.endswith(".csv"))
        assert sorted(trial["tables"]) == csvs
        for stem in csvs:
            want = read_csv_columns(os.path.join(tdir, stem + ".csv"))
            for col, values in want.items():
                np.testing.assert_array_equal(trial["tables"][stem][col], values)
        with open(os.path.join(tdir, "summary.json")) as f:
            assert trial["summary"] == json.load(f)


def test_score_writes_the_cli_score(work, cli_dataset, cli_estimates):
    cli_out, py_out = work / "cli_score", str(work / "py_score")
    rc, stdout, err = run_cli("score", cli_dataset, cli_estimates, "--out", cli_out)
    assert rc == 0, err
    r = rfulab.score(cli_dataset, cli_estimates, py_out)
    assert_same_files(str(cli_out), py_out)
    assert r["table1"] in stdout and r["table2"] in stdout
    rows = list(csv.DictReader(open(os.path.join(py_out, "rmse.csv"), newline="")))
    assert len(rows) == len(r["rmse"]) > 0
    for row, got in zip(rows, r["rmse"]):
        assert float(row["rmse_deg"]) == pytest.approx(got["rmse_deg"], rel=1e-12)
        assert row["method"] == got["method"]


def test_estimate_orientation_gives_the_cli_orientations(cli_dataset, cli_estimates):
    # The batch filter on a dataset's IMU columns is what `rfulab estimate` wrote for that IMU (its files hold
    # the canonical hemisphere w >= 0, normalised again: equal to the rounding of that normalisation).
    d = rfulab.load_dataset(cli_dataset)
    e = rfulab.load_estimates(cli_estimates)
    for tid, trial in d["trials"].items():
        for imu, columns in trial["imu"].items():
            q_ES = rfulab.canonical(rfulab.estimate_orientation(*rfulab.imu_arrays(columns), filter="complementary"))
            want = rfulab.quat_columns(e["trials"][tid]["tables"]["orientation_" + imu], "q_ES")
            np.testing.assert_allclose(q_ES, want, rtol=0, atol=NORMALISE_ROUNDING, err_msg=f"{tid} {imu}")
