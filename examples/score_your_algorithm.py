#!/usr/bin/python3
"""Score an algorithm of your own with rfulab: load a dataset, estimate joint angles with a few lines of numpy,
write the estimates layout any program can write (docs/dataset_format.md, "Estimates of other programs") and run
`rfulab score` on it.

The algorithm here is deliberately small: per IMU a 6D complementary filter (gyroscope integration with a gentle
pull of the predicted gravity towards the accelerometer), started from the simulated initial orientation, and the
joint angles of each pair through the manifest's true mountings, decomposed in the pair's Cardan sequence. Its
relative heading drifts, which the score shows. (Starting from the truth and using the true mountings is only
possible on simulated data: replace both for a real method.)

Conventions (docs/conventions.md): quaternions [w, x, y, z], Hamilton, q_AB maps B coordinates into A; gyroscope
rad/s, accelerometer m/s^2 (specific force), angles in degrees in the files.

Usage:
    /usr/bin/python3 examples/score_your_algorithm.py --rfulab build/rfulab \
        --dataset D --out E --score S                    # an existing dataset (a rig or walking dataset)
    /usr/bin/python3 examples/score_your_algorithm.py --rfulab build/rfulab \
        --scenario simgen/scenarios/arm_rig.yaml --work W   # generate D first, into W/dataset
"""

import argparse
import csv
import json
import os
import subprocess
import sys

import numpy as np


def qmul(a, b):
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return np.array([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])


def qconj(q):
    return np.array([q[0], -q[1], -q[2], -q[3]])


def qrot(q, v):
    return qmul(qmul(q, np.array([0.0, *v])), qconj(q))[1:]


def qexp(rotvec):
    angle = np.linalg.norm(rotvec)
    if angle < 1e-12:
        return np.array([1.0, *(0.5 * rotvec)]) / np.sqrt(1.0 + 0.25 * angle * angle)
    axis = rotvec / angle
    return np.array([np.cos(angle / 2), *(np.sin(angle / 2) * axis)])


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, data = rows[0], np.array(rows[1:], dtype=float)
    return {name: data[:, i] for i, name in enumerate(header)}


def complementary_6d(t, gyr, acc, q0, gain=0.02):
    """q_ES per sample: integrate the body rate, then rotate the estimate a little so that the predicted
    vertical (E's +z) turns towards the measured specific force."""
    q = np.array(q0, dtype=float)
    out = np.empty((len(t), 4))
    for i in range(len(t)):
        if i > 0:
            q = qmul(q, qexp(gyr[i] * (t[i] - t[i - 1])))
        a = acc[i]
        if np.linalg.norm(a) > 1e-6:
            up_E = qrot(q, a / np.linalg.norm(a))  # the measured "up" seen in E
            q = qmul(qexp(gain * np.cross(up_E, [0.0, 0.0, 1.0])), q)
        q /= np.linalg.norm(q)
        out[i] = q
    return out


def cardan(q, sequence):
    """Intrinsic Cardan angles [rad] of a rotation for a Tait-Bryan sequence such as "ZXY" (R = R1 R2 R3)."""
    w, x, y, z = q
    R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                  [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                  [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
    i, j, k = ("XYZ".index(c) for c in sequence)
    sign = 1.0 if (j - i) % 3 == 1 else -1.0  # cyclic or not
    a2 = np.arcsin(np.clip(sign * R[i, k], -1.0, 1.0))
    a1 = np.arctan2(-sign * R[j, k], R[k, k])
    a3 = np.arctan2(-sign * R[i, j], R[i, i])
    return np.array([a1, a2, a3])


def estimate(dataset, out, orientation=None):
    """Writes the estimates of every trial of `dataset` into `out`. `orientation(imu, trial_dir, t, gyr, acc, q0)`
    replaces the filter when given (tests/examples/check_score_example.py passes the simulated truth)."""
    manifest = json.load(open(os.path.join(dataset, "manifest.json")))
    mountings = {}
    for subject in manifest.get("subjects", []):
        mountings[subject["id"]] = {imu: np.array(m["q_SB"]) for imu, m in subject.get("mountings", {}).items()}
    trials = []
    for trial in manifest["trials"]:
        tid = trial["id"]
        src = os.path.join(dataset, "trials", tid)
        dst = os.path.join(out, "trials", tid)
        os.makedirs(dst, exist_ok=True)
        q_ES = {}
        t = None
        for imu in (i["name"] for i in manifest["imus"]):
            s = read_csv(os.path.join(src, imu + ".csv"))
            truth = read_csv(os.path.join(src, "truth_" + imu + ".csv"))
            t = s["t_s"]
            gyr = np.column_stack([s["gyr_x_rad_s"], s["gyr_y_rad_s"], s["gyr_z_rad_s"]])
            acc = np.column_stack([s["acc_x_m_s2"], s["acc_y_m_s2"], s["acc_z_m_s2"]])
            q0 = [truth["q_WS_qw"][0], truth["q_WS_qx"][0], truth["q_WS_qy"][0], truth["q_WS_qz"][0]]
            q_ES[imu] = (orientation or (lambda _i, _d, *args: complementary_6d(*args)))(imu, src, t, gyr, acc, q0)
            with open(os.path.join(dst, "orientation_" + imu + ".csv"), "w", newline="") as f:
                w = csv.writer(f)
                w.writerow(["t_s", "q_ES_qw", "q_ES_qx", "q_ES_qy", "q_ES_qz"])
                for ti, q in zip(t, q_ES[imu]):
                    w.writerow([repr(float(ti))] + [repr(float(c)) for c in q])
        q_SB = mountings[trial.get("subject", "")]
        for pair in manifest["pairs"]:
            joint, p, d = pair["joint"], pair["proximal"], pair["distal"]
            sequence = pair.get("sequence", "ZXY")
            names = pair.get("axis_names", ["flexion", "adduction", "rotation"])
            signs = np.array(pair.get("signs", [1, 1, 1]), dtype=float)
            with open(os.path.join(dst, joint + "_mine.csv"), "w", newline="") as f:
                w = csv.writer(f)
                w.writerow(["t_s", "q_E1E2_qw", "q_E1E2_qx", "q_E1E2_qy", "q_E1E2_qz"] +
                           [f"{joint}_{n}_deg" for n in names])
                for i, ti in enumerate(t):
                    # No reference frame unification: both estimates are taken to share one frame (q_E1E2 = 1).
                    q_BpBd = qmul(qconj(qmul(q_ES[p][i], q_SB[p])), qmul(q_ES[d][i], q_SB[d]))
                    angles = signs * np.degrees(cardan(q_BpBd, sequence))
                    w.writerow([repr(float(ti)), 1, 0, 0, 0] + [repr(float(a)) for a in angles])
        trials.append({"id": tid, "dir": "trials/" + tid})
    with open(os.path.join(out, "manifest.json"), "w") as f:
        json.dump({"format": "rfulab-estimates", "format_version": 1, "methods": ["mine"], "trials": trials}, f,
                  indent=2)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rfulab", required=True, help="path of the rfulab executable")
    ap.add_argument("--dataset", help="an existing dataset")
    ap.add_argument("--scenario", help="generate this scenario first (into --work/dataset)")
    ap.add_argument("--work", help="working folder for --scenario (dataset, estimates, score)")
    ap.add_argument("--out", help="estimates folder to write (default: <work>/estimates)")
    ap.add_argument("--score", help="score folder to write (default: <work>/score)")
    a = ap.parse_args()
    if a.scenario:
        if not a.work:
            ap.error("--scenario needs --work")
        a.dataset = os.path.join(a.work, "dataset")
        subprocess.run([a.rfulab, "generate", a.scenario, "--out", a.dataset], check=True)
    if not a.dataset:
        ap.error("give --dataset or --scenario")
    out = a.out or os.path.join(a.work or ".", "estimates")
    score = a.score or os.path.join(a.work or ".", "score")
    estimate(a.dataset, out)
    result = subprocess.run([a.rfulab, "score", a.dataset, out, "--out", score], capture_output=True, text=True)
    sys.stdout.write(result.stdout)
    sys.stderr.write(result.stderr)
    return result.returncode


if __name__ == "__main__":
    sys.exit(main())
