"""A per-block dataset through load_dataset: the calibration recordings of each block, read as the files say, and
every trial's reference to them (docs/dataset_format.md, "Calibration recordings")."""

import json
import os

import numpy as np
import pytest

import rfulab
from conftest import run_cli, tiny_walking_scenario
from test_against_cli import read_csv_columns

BLOCK_REST_S = 5.0


@pytest.fixture(scope="module")
def block_dataset(work):
    path = tiny_walking_scenario(str(work / "tiny_block.yaml"))
    text = open(path).read()
    for old, new in [("trials: 1", "trials: 2"),
                     ("transition_s: 1", f"transition_s: 1\n  calibration: per_block\n  block_rest_s: {BLOCK_REST_S}")]:
        assert old in text, old
        text = text.replace(old, new)
    open(path, "w").write(text)
    out = work / "block_dataset"
    rc, _, err = run_cli("generate", path, "--out", out)
    assert rc == 0, err
    return str(out)


def manifest_of(path):
    with open(os.path.join(path, "manifest.json")) as f:
        return json.load(f)


def test_calibration_recordings_are_read_as_the_files_say(block_dataset):
    m = manifest_of(block_dataset)
    d = rfulab.load_dataset(block_dataset)
    assert list(d["calibrations"]) == [c["id"] for c in m["calibrations"]]
    assert sorted(d["calibrations"]) == ["s01_cal_post", "s01_cal_pre", "s02_cal_post", "s02_cal_pre"]
    for c in m["calibrations"]:
        rec = d["calibrations"][c["id"]]
        assert rec["kind"] == c["kind"]
        assert rec["subject"] == c["subject"] == c["id"][:3]
        cdir = os.path.join(block_dataset, "calibrations", c["id"])
        for imu in m["imus"]:
            name = imu["name"] if isinstance(imu, dict) else imu
            for stem, got in [(name, rec["imu"][name]), ("truth_" + name, rec["truth"][name])]:
                want = read_csv_columns(os.path.join(cdir, stem + ".csv"))
                assert len(want["t_s"]) == c["imu_samples"]
                for col, values in want.items():
                    np.testing.assert_array_equal(got[col], values, err_msg=f"{c['id']}/{stem}.csv {col}")
        angles = read_csv_columns(os.path.join(cdir, "angles.csv"))
        for col, values in angles.items():
            np.testing.assert_array_equal(rec["angles"][col], values)
        suffix = "_" + c["kind"]
        assert [p["label"] for p in rec["phases"]] == [
            "static" + suffix, "functional" + suffix, "hip_abduction" + suffix]
        assert rec["calibration"] is None


def test_trials_name_their_block_and_its_clock(block_dataset):
    m = manifest_of(block_dataset)
    d = rfulab.load_dataset(block_dataset)
    for t in m["trials"]:
        got = d["trials"][t["id"]]
        subject = t["id"][:3]
        want = {"pre": subject + "_cal_pre", "post": subject + "_cal_post"}
        assert got["calibration"] == want == t["calibration"]
        assert [p["label"] for p in got["phases"]] == ["rest", "walking"]
    # The block's clock, in closed form: the recordings follow one another with block_rest_s between them.
    for subject in ("s01", "s02"):
        trials = [t for tid, t in d["trials"].items() if tid.startswith(subject + "_")]
        assert len(trials) == 2
        order = [d["calibrations"][subject + "_cal_pre"], *trials, d["calibrations"][subject + "_cal_post"]]
        start = 0.0
        for rec in order:
            assert rec["block_start_s"] == pytest.approx(start, abs=1e-9), rec["id"]
            start += rec["duration_s"] + BLOCK_REST_S


def test_reading_some_trials_reads_their_calibrations_only(block_dataset, cli_dataset):
    one = rfulab.load_dataset(block_dataset, trials=["s02_t2"])
    assert list(one["trials"]) == ["s02_t2"]
    assert list(one["calibrations"]) == ["s02_cal_pre", "s02_cal_post"]  # not the other subject's
    # A dataset whose trials hold their own calibration phases has none.
    plain = rfulab.load_dataset(cli_dataset)
    assert plain["calibrations"] == {}
    assert all(t["calibration"] is None for t in plain["trials"].values())


def test_hdf5_holds_the_same_calibration_recordings(work, block_dataset):
    out = work / "block_dataset_h5"
    rc, _, err = run_cli("generate", work / "tiny_block.yaml", "--out", out, "--format", "hdf5")
    assert rc == 0, err
    c, h = rfulab.load_dataset(block_dataset), rfulab.load_dataset(str(out))
    assert list(h["calibrations"]) == list(c["calibrations"])
    for cid, rec in c["calibrations"].items():
        for name, cols in rec["imu"].items():
            for col, values in cols.items():
                np.testing.assert_array_equal(h["calibrations"][cid]["imu"][name][col], values)
        assert h["calibrations"][cid]["block_start_s"] == rec["block_start_s"]
