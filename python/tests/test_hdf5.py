"""HDF5 storage through Python: rfulab.generate/estimate(format="hdf5") and load_dataset/load_estimates give the
numbers of the CSV twins bit for bit, the file is the CLI's, and h5py reads the same values without rfulab."""

import h5py
import numpy as np
import pytest

import rfulab
from conftest import run_cli

METHODS = ["none", "gravity"]


def assert_same_tables(a, b):
    assert a.keys() == b.keys()
    for name in a:
        assert a[name].keys() == b[name].keys(), name
        for col in a[name]:
            assert np.array_equal(a[name][col], b[name][col], equal_nan=True), (name, col)


@pytest.fixture(scope="session")
def h5_dataset(work, scenario):
    out = str(work / "h5_dataset")
    rfulab.generate(scenario, out, format="hdf5")
    return out


def test_load_dataset_reads_hdf5_like_csv(cli_dataset, h5_dataset):
    c, h = rfulab.load_dataset(cli_dataset), rfulab.load_dataset(h5_dataset)
    assert h["manifest"]["storage"]["format"] == "hdf5"
    assert c["trials"].keys() == h["trials"].keys()
    for tid in c["trials"]:
        ct, ht = c["trials"][tid], h["trials"][tid]
        assert_same_tables(ct["imu"], ht["imu"])
        assert_same_tables(ct["truth"], ht["truth"])
        for col in ct["angles"]:
            assert np.array_equal(ct["angles"][col], ht["angles"][col]), col
        assert ct["phases"] == ht["phases"]
    # h5py alone sees the same IMU samples.
    tid = next(iter(h["trials"]))
    with h5py.File(f"{h5_dataset}/dataset.h5", "r") as f:
        d = f[f"trials/{tid}/thigh"]
        cols = [c.decode() if isinstance(c, bytes) else c for c in d.attrs["columns"]]
        assert np.array_equal(d[:, cols.index("gyr_x_rad_s")], h["trials"][tid]["imu"]["thigh"]["gyr_x_rad_s"])


def test_the_cli_writes_the_same_numbers(work, scenario, h5_dataset):
    out = work / "h5_cli"
    rc, _, err = run_cli("generate", scenario, "--out", out, "--format", "hdf5")
    assert rc == 0, err
    a, b = rfulab.load_dataset(str(out)), rfulab.load_dataset(h5_dataset)
    for tid in a["trials"]:
        assert_same_tables(a["trials"][tid]["imu"], b["trials"][tid]["imu"])


def test_estimates_in_hdf5_load_like_csv(work, cli_dataset, h5_dataset):
    ec, eh = str(work / "est_csv"), str(work / "est_h5")
    rfulab.estimate(cli_dataset, ec, methods=METHODS, filter="truth")
    rfulab.estimate(h5_dataset, eh, methods=METHODS, filter="truth", format="hdf5")
    c, h = rfulab.load_estimates(ec), rfulab.load_estimates(eh)
    assert h["manifest"]["storage"]["file"] == "estimates.h5"
    for tid in c["trials"]:
        assert_same_tables(c["trials"][tid]["tables"], h["trials"][tid]["tables"])
        assert "knee_gravity" in h["trials"][tid]["tables"]


def test_storage_options_csv_cannot_honour_raise(work, scenario):
    with pytest.raises(ValueError, match="--float32: needs --format hdf5"):
        rfulab.generate(scenario, str(work / "never"), float32=True)
    with pytest.raises(ValueError, match="format: value 'zarr'"):
        rfulab.generate(scenario, str(work / "never"), format="zarr")
