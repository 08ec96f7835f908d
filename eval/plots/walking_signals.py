#!/usr/bin/env python3
"""Figure of one walking trial: ground-truth hip/knee/ankle angles over a few strides, and the simulated
thigh/shank/foot gyroscope and accelerometer signals.

usage: walking_signals.py <dataset-dir> [--trial s01_t1] [--seconds 5] [--out walking.png]
Reads the dataset's CSVs (format v1) only.
"""
import argparse
import csv
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def load(path: Path):
    return np.genfromtxt(path, delimiter=",", names=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dataset")
    ap.add_argument("--trial", default=None, help="trial id (default: the first)")
    ap.add_argument("--seconds", type=float, default=5.0, help="length of the window shown [s]")
    ap.add_argument("--out", default="walking.png")
    a = ap.parse_args()
    root = Path(a.dataset)
    trial = a.trial or sorted(p.name for p in (root / "trials").iterdir())[0]
    tdir = root / "trials" / trial
    with open(tdir / "phases.csv", newline="") as f:
        walk = next(r for r in csv.DictReader(f) if r["phase"] == "walking")
    t0 = float(walk["t_start_s"]) + 0.3 * (float(walk["t_end_s"]) - float(walk["t_start_s"]))
    t1 = t0 + a.seconds
    ang = load(tdir / "angles.csv")
    sel = (ang["t_s"] >= t0) & (ang["t_s"] <= t1)
    fig, axes = plt.subplots(3, 3, figsize=(13, 8.5), sharex=True)
    for col, joint in enumerate(["hip", "knee", "ankle"]):
        ax = axes[0, col]
        for axis, style in (("flexion", "-"), ("adduction", "--"), ("rotation", ":")):
            ax.plot(ang["t_s"][sel] - t0, ang[f"{joint}_{axis}_deg"][sel], style, label=axis)
        ax.set_title(f"{joint} angle (truth)")
        ax.set_ylabel("deg")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    for col, imu in enumerate(["thigh", "shank", "foot"]):
        d = load(tdir / f"{imu}.csv")
        s = (d["t_s"] >= t0) & (d["t_s"] <= t1)
        ax = axes[1, col]
        for k in "xyz":
            ax.plot(d["t_s"][s] - t0, np.degrees(d[f"gyr_{k}_rad_s"][s]), lw=0.8, label=k)
        ax.set_title(f"{imu} gyroscope")
        ax.set_ylabel("deg/s")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        ax = axes[2, col]
        for k in "xyz":
            ax.plot(d["t_s"][s] - t0, d[f"acc_{k}_m_s2"][s], lw=0.8, label=k)
        norm = np.sqrt(sum(d[f"acc_{k}_m_s2"][s] ** 2 for k in "xyz"))
        ax.plot(d["t_s"][s] - t0, norm, "k", lw=1.0, label="|acc|")
        ax.set_title(f"{imu} accelerometer")
        ax.set_ylabel("m/s²")
        ax.set_xlabel(f"time from {t0:.1f} s (s)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(f"{root.name} / {trial}: ground truth and simulated signals")
    fig.tight_layout()
    fig.savefig(a.out, dpi=110)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
