#!/usr/bin/env python3
"""Figures of the gimbal deviation analysis, drawn from the tidy CSVs of `rfulab study`.

usage: gimbal_deviation.py <results-dir>
writes <results-dir>/deviation.png (cf. Yi et al. 2021, Fig. 6) and subset_rmse.png (cf. Fig. 7).
"""
import csv
import sys
from collections import defaultdict
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main(results: Path) -> None:
    series = np.genfromtxt(results / "deviation_series.csv", delimiter=",", names=True)
    first = series[series["trial"] == series["trial"][0]]
    fig, axes = plt.subplots(4, 1, figsize=(9, 8), sharex=True)
    for ax, name, label in zip(axes, ["alpha_deg", "beta_deg", "gamma_deg", "angle_deg"],
                               ["Δα (deg)", "Δβ (deg)", "Δγ (deg)", "angle (deg)"]):
        ax.plot(first["t_s"], first[name], lw=0.8)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time (s)")
    axes[0].set_title("IMU2 (via j2) minus IMU3: Euler-angle differences, trial 1")
    fig.tight_layout()
    fig.savefig(results / "deviation.png", dpi=120)
    plt.close(fig)

    rmse = defaultdict(lambda: defaultdict(list))
    with open(results / "deviation.csv", newline="") as f:
        for row in csv.DictReader(f):
            rmse[row["axis"]][int(row["subset"])].append(float(row["rmse_deg"]))
    fig, axes = plt.subplots(1, 3, figsize=(10, 3.5))
    for ax, axis in zip(axes, ["alpha", "beta", "gamma"]):
        subsets = sorted(rmse[axis])
        means = [np.mean(rmse[axis][k]) for k in subsets]
        sds = [np.std(rmse[axis][k], ddof=1) if len(rmse[axis][k]) > 1 else 0.0 for k in subsets]
        ax.bar([str(k) for k in subsets], means, yerr=sds, capsize=4, color="#4c72b0")
        ax.set_title(f"Δ{axis}")
        ax.set_xlabel("subset")
        ax.set_ylabel("RMSE (deg)")
        ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    fig.savefig(results / "subset_rmse.png", dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(Path(sys.argv[1]))
