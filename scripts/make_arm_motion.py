#!/usr/bin/env python3
"""Writes simgen/scenarios/arm_motion.csv, the prescribed motion of models/arm.xml (right arm).

Rerun from the repository root (deterministic: no random numbers, the output is the same byte for byte):

    /usr/bin/python3 scripts/make_arm_motion.py

Columns (docs/scenarios.md, "Rig": the names are the model's joints):
    t_s                                  time [s], 100 Hz, 0 to 30 s inclusive (3001 rows)
    thorax_x_m, thorax_y_m, thorax_z_m   free joint: thorax origin in the world W (ENU, z up) [m]
    thorax_qw, _qx, _qy, _qz             free joint: orientation of the thorax in W, q_W,thorax
    shoulder_qw, _qx, _qy, _qz           ball joint: orientation of the upper arm in the thorax frame
    elbow_flexion_deg, forearm_pronation_deg, wrist_flexion_deg, wrist_deviation_deg   hinges [deg]
Quaternions are Hamilton, scalar first (w, x, y, z), exactly MuJoCo's free/ball qpos: the orientation of the
child body frame in its parent frame (the world for the free joint). Signs are continuous from row to row (a
row's quaternion is negated if its dot product with the previous row's is negative); with these motions every
w stays positive, so the files' canonical w >= 0 also holds. Angles in degrees, positions in metres.

Segment frames (models/arm.xml): X anterior, Y superior, Z to the right (lateral); at qpos0 they coincide, and
the thorax is turned +90 deg about x_W (X -> x_W, Y -> z_W, Z -> -y_W), so qpos0 is thorax at (0, 0, 1.3) m with
q = (sqrt(1/2), sqrt(1/2), 0, 0), the shoulder at identity and every hinge at 0.

Phases:
    0-3 s   static_pre: everything at qpos0.
    3-6 s   functional calibration: elbow flexion-extension only, 0 -> 110 deg -> 0 twice.
    6-30 s  activities of daily living: every joint moves (ramped in over 6-7.5 s and out over 28.5-30 s).
Shoulder: R = Rz(flex) Rx(-abd) Ry(rot) (intrinsic Z, X', Y'' in the thorax frame). Rz(+) swings the hanging
arm forward (+X): flexion; Rx(-abd) with abd > 0 raises it sideways, away from the body (+Z): abduction (a
positive X rotation would be adduction, as for the ISB hip); Ry(+) with the elbow flexed turns the forearm
medially: internal rotation. Ranges during the ADL phase: flexion 0-90, abduction 0-60, rotation +-40,
elbow 10-130, pronation +-70, wrist flexion +-40, deviation +-15 deg; thorax sway +-5 mm per world axis and
+-3 deg about its own Z, X', Y'' (after the +90 deg base turn).

Smoothness: every signal is infinitely differentiable. Movements are sums of sinusoids (0.1-0.8 Hz) times an
envelope made of C-infinity steps S(u) = psi(u) / (psi(u) + psi(1 - u)), psi(u) = exp(-1/u) for u > 0 else 0,
whose every derivative vanishes at both ends; the elbow calibration is a chain of such steps. So at the phase
boundaries (3 s, 6 s) and at 30 s every joint is at rest with zero velocity, acceleration and all higher
derivatives.
"""

import math
import os

import numpy as np

RATE_HZ = 100
DURATION_S = 30.0
STATIC_END_S = 3.0
CAL_END_S = 6.0
ADL_RAMP_S = 1.5
THORAX_POS0 = np.array([0.0, 0.0, 1.3])
DEG = math.pi / 180.0

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, "simgen", "scenarios", "arm_motion.csv")

HEADER = ("t_s,thorax_x_m,thorax_y_m,thorax_z_m,thorax_qw,thorax_qx,thorax_qy,thorax_qz,"
          "shoulder_qw,shoulder_qx,shoulder_qy,shoulder_qz,elbow_flexion_deg,forearm_pronation_deg,"
          "wrist_flexion_deg,wrist_deviation_deg")


def smooth_step(u):
    """C-infinity step: 0 for u <= 0, 1 for u >= 1, every derivative 0 at both ends."""
    u = np.asarray(u, dtype=float)
    a = np.where(u > 0, np.exp(-1.0 / np.where(u > 0, u, 1.0)), 0.0)
    b = np.where(u < 1, np.exp(-1.0 / np.where(u < 1, 1.0 - u, 1.0)), 0.0)
    return a / (a + b)


def adl_envelope(t):
    """0 until 6 s, ramps to 1 over 6-7.5 s, back to 0 over 28.5-30 s."""
    return smooth_step((t - CAL_END_S) / ADL_RAMP_S) * smooth_step((DURATION_S - t) / ADL_RAMP_S)


def calibration_elbow_deg(t):
    """Elbow 0 -> 110 -> 0 deg twice in 3-6 s: four C-infinity steps of 0.75 s each."""
    peak, step = 110.0, 0.75
    t0 = STATIC_END_S
    return peak * (smooth_step((t - t0) / step) - smooth_step((t - t0 - step) / step)
                   + smooth_step((t - t0 - 2 * step) / step) - smooth_step((t - t0 - 3 * step) / step))


# Band-limited "activity" signals: (amplitude, frequency [Hz], phase [rad]) per component, fixed tables.
COMPONENTS = {
    "sh_flex": [(1.0, 0.13, 0.3), (0.6, 0.31, 2.1), (0.3, 0.57, 4.0)],
    "sh_abd": [(1.0, 0.11, 1.7), (0.5, 0.27, 0.4), (0.3, 0.49, 5.2)],
    "sh_rot": [(1.0, 0.17, 3.1), (0.6, 0.41, 1.2), (0.3, 0.73, 0.5)],
    "elbow": [(1.0, 0.21, 4.4), (0.7, 0.37, 0.9), (0.3, 0.67, 2.6)],
    "pron": [(1.0, 0.19, 2.5), (0.6, 0.43, 5.6), (0.4, 0.79, 1.1)],
    "w_flex": [(1.0, 0.23, 0.8), (0.6, 0.53, 3.3), (0.3, 0.71, 5.9)],
    "w_dev": [(1.0, 0.29, 1.9), (0.5, 0.61, 4.7), (0.3, 0.77, 0.2)],
    "th_x": [(1.0, 0.12, 0.6), (0.4, 0.33, 2.8)],
    "th_y": [(1.0, 0.14, 3.6), (0.4, 0.29, 1.4)],
    "th_z": [(1.0, 0.10, 5.0), (0.4, 0.37, 0.1)],
    "th_rz": [(1.0, 0.15, 2.2), (0.4, 0.47, 4.9)],
    "th_rx": [(1.0, 0.18, 0.9), (0.4, 0.39, 3.7)],
    "th_ry": [(1.0, 0.11, 4.1), (0.4, 0.44, 1.6)],
}

# Normalisation grid: 1 kHz over the ADL phase (the maxima between its points differ by < 1e-6).
_T_NORM = np.linspace(CAL_END_S, DURATION_S, int(round((DURATION_S - CAL_END_S) * 1000)) + 1)


def _raw(name, t):
    return sum(a * np.sin(2 * math.pi * f * t + p) for a, f, p in COMPONENTS[name])


def unit_signal(name, t):
    """The named sum of sinusoids scaled into [-0.98, 0.98] over the ADL phase."""
    return 0.98 * _raw(name, t) / np.max(np.abs(_raw(name, _T_NORM)))


def span(name, t, lo, hi):
    """Activity between lo and hi, times the ADL envelope (so 0 at rest)."""
    return adl_envelope(t) * (0.5 * (lo + hi) + 0.5 * (hi - lo) * unit_signal(name, t))


def axis_quat(axis, angle_rad):
    """Quaternions (w, x, y, z) of rotations by angle_rad (array) about a body axis 0=X, 1=Y, 2=Z."""
    q = np.zeros((len(angle_rad), 4))
    q[:, 0] = np.cos(0.5 * angle_rad)
    q[:, 1 + axis] = np.sin(0.5 * angle_rad)
    return q


def quat_mul(a, b):
    """Hamilton product of rows, scalar first."""
    aw, ax, ay, az = a.T
    bw, bx, by, bz = b.T
    return np.stack([aw * bw - ax * bx - ay * by - az * bz,
                     aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw], axis=1)


def zxy(a1, a2, a3):
    """R = Rz(a1) Rx(a2) Ry(a3), intrinsic, angles in rad."""
    return quat_mul(quat_mul(axis_quat(2, a1), axis_quat(0, a2)), axis_quat(1, a3))


def continuous(q):
    """Unit norm, and each row's sign chosen so that its dot product with the previous row's is >= 0."""
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    for i in range(1, len(q)):
        if np.dot(q[i], q[i - 1]) < 0:
            q[i] = -q[i]
    return q


def main():
    n = int(round(DURATION_S * RATE_HZ)) + 1
    t = np.arange(n) / RATE_HZ

    # Shoulder, elbow, forearm, wrist [deg].
    sh_flex = span("sh_flex", t, 0.0, 90.0)
    sh_abd = span("sh_abd", t, 0.0, 60.0)
    sh_rot = span("sh_rot", t, -40.0, 40.0)
    elbow = calibration_elbow_deg(t) + span("elbow", t, 10.0, 130.0)
    pron = span("pron", t, -70.0, 70.0)
    w_flex = span("w_flex", t, -40.0, 40.0)
    w_dev = span("w_dev", t, -15.0, 15.0)

    # Thorax sway: +-5 mm about the qpos0 position, +-3 deg about its own Z, X', Y'' after the base turn.
    pos = THORAX_POS0 + np.stack([span(k, t, -0.005, 0.005) for k in ("th_x", "th_y", "th_z")], axis=1)
    q_base = axis_quat(0, np.full(n, 90.0 * DEG))  # thorax body quat in models/arm.xml: Y -> z_W
    sway = zxy(*(span(k, t, -3.0, 3.0) * DEG for k in ("th_rz", "th_rx", "th_ry")))
    q_thorax = continuous(quat_mul(q_base, sway))
    q_shoulder = continuous(zxy(sh_flex * DEG, -sh_abd * DEG, sh_rot * DEG))

    # Exact rest where the motion is at rest (removes 1e-300-sized tails of the steps from the file).
    static = t <= STATIC_END_S
    q_thorax[t <= CAL_END_S] = q_base[0]
    pos[t <= CAL_END_S] = THORAX_POS0
    q_shoulder[t <= CAL_END_S] = (1.0, 0.0, 0.0, 0.0)
    for a in (pron, w_flex, w_dev):
        a[t <= CAL_END_S] = 0.0
    elbow[static] = 0.0

    def g(x, digits):
        # The steps' tails (|x| < 1e-12 near a boundary, down to 1e-300) are written as 0, and so is -0.
        s = "%.*g" % (digits, 0.0 if abs(x) < 1e-12 else x)
        return "0" if s == "-0" else s

    rows = [HEADER]
    for i in range(n):
        f = [g(t[i], 9)] + [g(v, 9) for v in pos[i]] + [g(v, 12) for v in q_thorax[i]]
        f += [g(v, 12) for v in q_shoulder[i]] + [g(v[i], 9) for v in (elbow, pron, w_flex, w_dev)]
        rows.append(",".join(f))
    out = os.path.normpath(OUT)
    with open(out, "w", newline="\n") as fh:
        fh.write("\n".join(rows) + "\n")

    # Summary.
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    print("%s: %d rows, %d columns, %d bytes" % (out, data.shape[0], data.shape[1], os.path.getsize(out)))
    for j, name in enumerate(HEADER.split(",")):
        print("  %-22s min %12.6g  max %12.6g" % (name, data[:, j].min(), data[:, j].max()))


if __name__ == "__main__":
    main()
