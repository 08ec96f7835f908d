#!/usr/bin/env python3
"""Figures of a sweep, drawn from its summary.csv and sweep.json (`rfulab sweep`).

usage: sweep.py <sweep-dir>
writes <sweep-dir>/sweep_<axis>.png per axis: per joint, the joint angle RMSE (mean over the joint's three axes)
and the correction error against the axis's values, one line per method; other axes are averaged over.
"""
import csv
import json
import sys
from collections import defaultdict
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

JOINTS = ["hip", "knee", "ankle"]


def as_numbers(labels):
    try:
        return [float(x) for x in labels]
    except ValueError:
        return None


def main(out: Path) -> None:
    spec = json.loads((out / "sweep.json").read_text())
    with open(out / "summary.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    methods = []
    for r in rows:
        if r["method"] not in methods:
            methods.append(r["method"])
    cmap = plt.get_cmap("tab10")
    colors = {m: cmap(i % 10) for i, m in enumerate(methods)}
    for axis in spec["axes"]:
        name, labels = axis["name"], axis["labels"]
        numeric = as_numbers(labels)
        x = numeric if numeric is not None else list(range(len(labels)))
        joints = [j for j in JOINTS if any(r["joint"] == j for r in rows)]
        fig, axes = plt.subplots(len(joints), 2, figsize=(11, 2.8 * len(joints)), squeeze=False, sharex=True)
        for row, joint in enumerate(joints):
            for col, metric in enumerate(["rmse_deg", "correction_error_deg"]):
                ax = axes[row, col]
                acc = defaultdict(list)
                for r in rows:
                    if r["joint"] == joint and r["metric"] == metric:
                        acc[(r["method"], r[name])].append(float(r["mean"]))
                for m in methods:
                    y = [np.mean(acc[(m, lab)]) if acc[(m, lab)] else np.nan for lab in labels]
                    ax.plot(x, y, marker="o", ms=3, color=colors[m], label=m)
                ax.set_yscale("log")
                ax.grid(alpha=0.3)
                ax.set_ylabel(f"{joint}\n" + ("joint angle RMSE (deg)" if col == 0 else "correction error (deg)"))
                if numeric is None:
                    ax.set_xticks(x)
                    ax.set_xticklabels(labels, rotation=30, ha="right", fontsize=8)
        for ax in axes[-1]:
            ax.set_xlabel(f"{name} ({axis['key']})")
        axes[0, 0].legend(ncol=2, fontsize=7)
        fig.suptitle(f"sweep {spec['name']}: error against {name}")
        fig.tight_layout()
        fig.savefig(out / f"sweep_{name}.png", dpi=110)
        plt.close(fig)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(Path(sys.argv[1]))
