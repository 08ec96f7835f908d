#!/usr/bin/python3
"""Knee flexion from two IMUs with the rfulab Python package, plotted against the simulation's truth.

Loads a walking dataset (rfulab.load_dataset), runs an orientation filter on the thigh and shank IMUs
(rfulab.estimate_orientation), identifies the knee axis from the gyroscopes alone (rfulab.identify_joint_axis;
`rfulab estimate` adds the accelerometer residual on joint-centre accelerations), aligns each sensor to its
segment by functional calibration on the static_pre and functional_pre phases (rfulab.align_segment), estimates
the reference frame correction with an RFU method (rfulab.estimate_correction; default multi_vector) and computes the knee angles
(rfulab.joint_angles); then plots knee flexion against the dataset's exact angle (angles.csv) with matplotlib
and prints the RMSE over the walking phase.

Frames and units (docs/python.md): quaternions [w, x, y, z] named by frames (q_E1S1: thigh sensor S1 in its
filter's frame E1), rates rad/s, specific force m/s^2, field uT, angles rad inside and deg in the plot.

Usage (docs/python.md, "Example"):
    build/rfulab generate simgen/scenarios/quick_walking.yaml --out D
    PYTHONPATH=build/python /usr/bin/python3 examples/python_joint_angle.py D --out knee.png
"""

import argparse
import math

import numpy as np

import rfulab


def phase_mask(trial, t, label):
    mask = np.zeros(len(t), bool)
    for p in trial["phases"]:
        if p["label"] == label:
            mask |= (t >= p["t_start_s"]) & (t <= p["t_end_s"])
    return mask


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dataset", help="a walking dataset (rfulab generate)")
    ap.add_argument("--trial", help="trial id (default: the first)")
    ap.add_argument("--filter", default="complementary", help="one of rfulab.filter_names()")
    ap.add_argument("--method", default="multi_vector", help="one of rfulab.rfu_method_names()")
    ap.add_argument("--out", default="knee_flexion.png", help="PNG to write")
    args = ap.parse_args()

    d = rfulab.load_dataset(args.dataset, trials=[args.trial] if args.trial else None)
    trial = next(iter(d["trials"].values()))
    hints = {imu["name"]: np.array(imu["lateral_hint_S"]) for imu in d["manifest"]["imus"]}

    # Thigh = proximal sensor S1, shank = distal sensor S2 (the manifest's knee pair).
    t, gyr1, acc1, mag1 = rfulab.imu_arrays(trial["imu"]["thigh"])
    t2, gyr2, acc2, mag2 = rfulab.imu_arrays(trial["imu"]["shank"])
    assert np.array_equal(t, t2), "the two IMUs must be sampled together"

    # Orientation filter: q_E1S1, q_E2S2 (N, 4), each in its own reference frame.
    q_E1S1 = rfulab.estimate_orientation(t, gyr1, acc1, mag1, filter=args.filter)
    q_E2S2 = rfulab.estimate_orientation(t, gyr2, acc2, mag2, filter=args.filter)

    # Knee axis in both sensors (Seel 2014), signs from the nominal lateral axes.
    axis = rfulab.identify_joint_axis(gyr1, gyr2, j1_hint_S1=hints["thigh"], j2_hint_S2=hints["shank"])

    # Sensor-to-segment alignment q_SB (Palermo 2014): static posture, then flexion/extension.
    static, functional = phase_mask(trial, t, "static_pre"), phase_mask(trial, t, "functional_pre")
    q_S1B1 = rfulab.align_segment(acc1[static], gyr1[functional], hints["thigh"])["q_SB"]
    q_S2B2 = rfulab.align_segment(acc2[static], gyr2[functional], hints["shank"])["q_SB"]

    # Reference frame unification: q_E1E2(t) from the calibration movements and the whole series.
    together = [(p["t_start_s"], p["t_end_s"]) for p in trial["phases"] if p["label"].startswith("hip_abduction")]
    rfu = rfulab.estimate_correction(args.method, t, q_E1S1, q_E2S2, gyr1, gyr2, acc1, acc2, mag1, mag2,
                                     j1_S1=axis["j1_S1"], j2_S2=axis["j2_S2"], together=together, hinge=True)

    # Knee angles [flexion, adduction, rotation] [rad] through both alignments and the correction.
    angles = rfulab.joint_angles("knee", q_E1S1, q_S1B1, rfu["q_E1E2"], q_E2S2, q_S2B2)
    flexion_deg = np.degrees(angles[:, 0])
    truth_deg = trial["angles"]["knee_flexion_deg"]
    walking = phase_mask(trial, t, "walking")
    rmse = math.sqrt(np.mean((flexion_deg[walking] - truth_deg[walking]) ** 2))
    print(f"trial {trial['id']}: filter {args.filter}, method {args.method} ({rfu['status']}), "
          f"axis {axis['status']}: knee flexion RMSE over walking {rmse:.2f} deg")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(9, 3.5))
    ax.plot(t, truth_deg, "k-", lw=1.2, label="truth (simulation)")
    ax.plot(t, flexion_deg, "C1-", lw=1.0, label=f"{args.filter} + {args.method}")
    for p in trial["phases"]:
        if p["label"] == "walking":
            ax.axvspan(p["t_start_s"], p["t_end_s"], color="0.92", zorder=0)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("knee flexion [deg]")
    ax.set_title(f"{trial['id']}: RMSE over walking (shaded) {rmse:.2f} deg")
    ax.legend(loc="upper right")
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
