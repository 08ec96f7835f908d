"""h5py reads rfulab's dataset.h5 without rfulab (docs/dataset_format.md, "HDF5").

Generates one tiny walking and one gimbal scenario as CSV and as HDF5 with the rfulab binary, then,
with h5py and numpy alone, checks that every CSV file trials/<id>/<stream>.csv is the dataset
/trials/<id>/<stream>: the same values bit for bit (float64), the `columns` attribute equal to the
CSV header, a `units` attribute per column, and phases as a compound table. Usage:
check_h5py.py RFULAB_BINARY
"""
import os
import subprocess
import sys
import tempfile

import h5py
import numpy as np

WALKING = ("kind: walking\nseed: 3\nsubjects: 1\ntrials: 1\nduration_s: 2\n"
           "walking: {static_s: 0.5, functional_s: 2, hip_abduction_s: 2, transition_s: 0.5}\n")
GIMBAL = ("name: g\nseed: 2\ntrials: 1\nduration_s: 3\nanalysis: {subset_s: 1}\n"
          "imu: {preset: mpu9250}\n"
          "motion:\n  j2: {rest_start_s: 0.5, active_min_s: 1, active_max_s: 2}\n")


def text(v):
    return v.decode() if isinstance(v, bytes) else str(v)


def check(binary, tmp, name, yaml):
    scenario = os.path.join(tmp, name + ".yaml")
    with open(scenario, "w") as f:
        f.write(yaml)
    csv_dir, h5_dir = os.path.join(tmp, name + "_csv"), os.path.join(tmp, name + "_h5")
    subprocess.run([binary, "generate", scenario, "--out", csv_dir], check=True, capture_output=True)
    subprocess.run([binary, "generate", scenario, "--out", h5_dir, "--format", "hdf5"], check=True,
                   capture_output=True)
    assert sorted(os.listdir(h5_dir)) == ["dataset.h5", "manifest.json"], os.listdir(h5_dir)
    tables = 0
    with h5py.File(os.path.join(h5_dir, "dataset.h5"), "r") as h5:
        for root, _, files in os.walk(os.path.join(csv_dir, "trials")):
            for file in sorted(files):
                rel = os.path.relpath(os.path.join(root, file), csv_dir)[:-len(".csv")]
                d = h5["/" + rel]
                path = os.path.join(root, file)
                with open(path) as f:
                    header = f.readline().strip().split(",")
                if file == "phases.csv":
                    rows = [line.strip().split(",") for line in open(path).readlines()[1:]]
                    got = d[()]
                    assert [text(r["phase"]) for r in got] == [r[0] for r in rows], rel
                    assert np.array_equal(got["t_start_s"], [float(r[1]) for r in rows]), rel
                    continue
                want = np.genfromtxt(path, delimiter=",", skip_header=1, ndmin=2)
                got = d[()]
                assert d.dtype == np.float64, (rel, d.dtype)
                assert [text(c) for c in d.attrs["columns"]] == header, rel
                assert len(d.attrs["units"]) == len(header), rel
                assert got.shape == want.shape, (rel, got.shape, want.shape)
                assert np.array_equal(got, want, equal_nan=True), rel
                tables += 1
    assert tables >= 4, tables
    print(f"{name}: {tables} tables equal to their CSV files")


def main():
    binary = sys.argv[1]
    with tempfile.TemporaryDirectory() as tmp:
        check(binary, tmp, "walking", WALKING)
        check(binary, tmp, "gimbal", GIMBAL)
        # Units of the walking IMU table, as a reader without rfulab sees them.
        with h5py.File(os.path.join(tmp, "walking_h5", "dataset.h5"), "r") as h5:
            units = [text(u) for u in h5["/trials/s01_t1/thigh"].attrs["units"]]
            assert units == ["s", "rad/s", "rad/s", "rad/s", "m/s^2", "m/s^2", "m/s^2", "uT", "uT",
                             "uT"], units


if __name__ == "__main__":
    main()
