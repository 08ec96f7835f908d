#!/usr/bin/env python3
"""Writes simgen/scenarios/legs_walk.bvh, a Biovision BVH file of both legs walking in place (treadmill).

Rerun from anywhere (deterministic: no random numbers, the output is the same byte for byte):

    /usr/bin/python3 scripts/make_legs_bvh.py

The script parses the file back (hierarchy, channel count, N rows of 24 numbers), checks the rest phase and the
sign conventions with a small forward kinematics, and prints a summary (frames, frame time, min/max of each
channel).

Hierarchy (OFFSETs in cm, each in its parent's frame):
    Hips (root, 6 channels: Xposition Yposition Zposition Zrotation Xrotation Yrotation)
      LeftUpLeg   OFFSET  9 -6 0    LeftLeg  OFFSET 0 -42 0    LeftFoot  OFFSET 0 -42 0    End Site 0 -6 15
      RightUpLeg  OFFSET -9 -6 0    RightLeg OFFSET 0 -42 0    RightFoot OFFSET 0 -42 0    End Site 0 -6 15
    every joint: CHANNELS 3 Zrotation Xrotation Yrotation.
    Row layout (24 columns, depth-first in the declared channel order):
       0-2  Hips X/Y/Z position      3-5  Hips Z/X/Y rotation
       6-8  LeftUpLeg  Z/X/Y         9-11 LeftLeg  Z/X/Y       12-14 LeftFoot  Z/X/Y
      15-17 RightUpLeg Z/X/Y        18-20 RightLeg Z/X/Y       21-23 RightFoot Z/X/Y

Conventions:
    Lengths in centimetres. BVH frame: Y up, the subject faces +Z, +X is the subject's LEFT (right-handed).
    Rotation channels in degrees, applied in the listed order as intrinsic rotations:
    "Zrotation Xrotation Yrotation" means R = Rz(a) Rx(b) Ry(c), a right-handed (counter-clockwise positive)
    rotation about the joint's own, moving axes; each joint's rotation is relative to its parent segment
    (the Hips' relative to the BVH world frame). All segment frames are parallel to the world at rest (all 0).

    Sagittal (both legs alike):
        Xrotation hip   = -hip flexion       (R_x(+) takes -Y towards -Z: the thigh swings backwards)
        Xrotation knee  = +knee flexion      (LeftLeg/RightLeg; the shank swings backwards)
        Xrotation ankle = -ankle dorsiflexion (toes up is negative; plantarflexion positive)
    Frontal (Zrotation; R_z(+) takes -Y towards +X, i.e. the distal end towards the subject's LEFT):
        left leg:  Zrotation = -adduction   (adduction moves the distal end towards the midline, -X)
        right leg: Zrotation = +adduction   (mirror)
        "adduction" is hip adduction, knee adduction (varus) and, at the ankle, inversion (the sole turned to
        face the midline), all towards the midline positive anatomically.
    Transverse (Yrotation; R_y(+) turns the toes, +Z, towards +X, the subject's LEFT):
        left leg:  Yrotation = -internal rotation (internal: the toes turn towards the midline)
        right leg: Yrotation = +internal rotation (mirror)
        at the ankle "internal rotation" is toe-in (foot adduction about the vertical axis).
    Pelvis (Hips rotation, relative to the world):
        Xrotation = +anterior tilt (the top of the pelvis forwards)
        Zrotation = +list / obliquity with the LEFT side up (the right side down)
        Yrotation = +rotation turning the face to the left (the right side of the pelvis forwards)
    Note: the anatomical labels of the Z and Y channels are exact only for small angles; the channel order puts
    the frontal-plane angle first (Z, then X flexion, then Y about the long axis), unlike the Grood-Suntay/ISB
    order (flexion first).

Motion: 12 s at 100 Hz, Frames: 1201 (t = 0, 0.01, ..., 12.00), Frame Time: 0.01.
    0-2 s   standing still: every angle 0, Hips position (0, 90, 0) cm (hip height 6 + 42 + 42).
    2-12 s  walking in place, stride frequency 0.9 Hz, stride phase p = 0.9 (t - 2) (p = 0: left heel strike),
            everything multiplied by a C-infinity envelope S((t - 2) / 1 s) rising from 0 to 1 over 2-3 s,
            S(u) = psi(u) / (psi(u) + psi(1 - u)), psi(u) = exp(-1/u) for u > 0 else 0: every derivative is 0
            at both ends, so the motion starts at rest.
    Joint curves: each is a truncated Fourier series (a few harmonics of the stride phase) of a periodic
    piecewise-linear template through normative keypoints (KEYPOINTS below), then scaled affinely so that its
    minimum and maximum over the cycle are exactly the listed range. Left stance 0-0.6, swing 0.6-1.
        hip flexion  -10..+32 deg (about +30 at heel strike, -10 at push-off), 4 harmonics
        knee flexion  +3..+60 deg (about 5 at heel strike and mid-stance, ~18 loading bump, 60 in swing), 6 h.
        ankle dorsiflexion -15..+10 deg (-15 at toe-off), 6 harmonics
        hip adduction +-5, hip internal rotation +-4, knee adduction +-2, knee internal rotation +-3,
        ankle inversion +-4, ankle internal rotation (toe-in) +-2 deg, 2-3 harmonics.
    The right leg has the same anatomical curves half a stride later (phase p - 0.5), with the frontal and
    transverse channels mirrored as above.
    Hips (stride phase p as above, all times the envelope):
        Yposition = 90 - 1.5 - 1.5 cos(4 pi (p - 0.3))   (87..90 cm: highest in mid-stance, lowest in double
                                                          support; +-1.5 cm at twice the stride frequency)
        Xposition = 2 cos(2 pi (p - 0.3))                (+-2 cm, towards the stance leg)
        Zposition = -sin(4 pi (p - 0.3))                 (+-1 cm fore-aft, slowest at mid-stance)
        Xrotation (tilt)     = 2 cos(4 pi (p - 0.45))    (+-2 deg, twice the stride frequency)
        Zrotation (list)     = 3 cos(2 pi (p - 0.17))    (+-3 deg, the swing side drops in loading response)
        Yrotation (rotation) = -5 cos(2 pi p)            (+-5 deg, the left side forwards at left heel strike)
    The pelvis curves are consistent with bilateral symmetry (half a stride later mirrored = the same).
"""

import math
import os

import numpy as np

RATE_HZ = 100
DURATION_S = 12.0
WALK_START_S = 2.0
RAMP_S = 1.0
STRIDE_HZ = 0.9
HIP_HEIGHT_CM = 90.0

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, "simgen", "scenarios", "legs_walk.bvh")

LEG_OFFSET_X = {"Left": 9.0, "Right": -9.0}
THIGH, SHANK, FOOT_DROP, FOOT_LEN, PELVIS_DROP = 42.0, 42.0, 6.0, 15.0, 6.0

# Anatomical curves over one stride of the LEFT leg (phase 0 = left heel strike): keypoints (phase, value) of a
# periodic piecewise-linear template, number of harmonics kept, and the exact (min, max) after scaling [deg].
KEYPOINTS = {
    "hip_flex": ([(0.0, 30), (0.10, 28), (0.30, 10), (0.52, -10), (0.62, 0), (0.75, 22), (0.87, 33)],
                 4, (-10.0, 32.0)),
    "knee_flex": ([(0.0, 4), (0.15, 18), (0.30, 8), (0.40, 5), (0.50, 10), (0.60, 38), (0.72, 60), (0.85, 35),
                   (0.95, 6)], 6, (3.0, 60.0)),
    "ankle_dorsi": ([(0.0, 0), (0.07, -7), (0.45, 10), (0.62, -15), (0.75, 0), (0.88, 2)], 6, (-15.0, 10.0)),
    "hip_add": ([(0.0, 0), (0.12, 5), (0.45, 2), (0.65, -5), (0.85, -1)], 3, (-5.0, 5.0)),
    "hip_int": ([(0.0, 0), (0.15, 4), (0.55, -4), (0.80, -1)], 2, (-4.0, 4.0)),
    "knee_add": ([(0.0, 0), (0.20, 2), (0.50, 0), (0.72, -2)], 2, (-2.0, 2.0)),
    "knee_int": ([(0.0, 0), (0.15, 3), (0.50, -1), (0.62, -3), (0.80, 2)], 3, (-3.0, 3.0)),
    "ankle_inv": ([(0.0, 2), (0.20, -4), (0.45, -2), (0.65, 4), (0.85, 1)], 3, (-4.0, 4.0)),
    "ankle_int": ([(0.0, 0), (0.30, -2), (0.65, 2)], 2, (-2.0, 2.0)),
}

_GRID = 4096  # template samples per stride (for the Fourier coefficients and the scaling)


def smooth_step(u):
    """C-infinity step: 0 for u <= 0, 1 for u >= 1, every derivative 0 at both ends."""
    u = np.asarray(u, dtype=float)
    a = np.where(u > 0, np.exp(-1.0 / np.where(u > 0, u, 1.0)), 0.0)
    b = np.where(u < 1, np.exp(-1.0 / np.where(u < 1, 1.0 - u, 1.0)), 0.0)
    return a / (a + b)


class Harmonic:
    """value(p) = c0 + sum_k a_k cos(2 pi k p) + b_k sin(2 pi k p), from a keypoint template."""

    def __init__(self, keypoints, n_harm, lo_hi):
        ph = np.array([k[0] for k in keypoints] + [1.0])
        val = np.array([k[1] for k in keypoints] + [keypoints[0][1]], dtype=float)
        g = np.arange(_GRID) / _GRID
        spec = np.fft.rfft(np.interp(g, ph, val)) / _GRID
        self.c0 = spec[0].real
        self.a = 2.0 * spec[1:n_harm + 1].real
        self.b = -2.0 * spec[1:n_harm + 1].imag
        raw = self._raw(g)
        lo, hi = lo_hi
        self.scale = (hi - lo) / (raw.max() - raw.min())
        self.shift = lo - self.scale * raw.min()

    def _raw(self, p):
        p = np.asarray(p, dtype=float)
        v = np.full(p.shape, self.c0)
        for k in range(len(self.a)):
            w = 2.0 * math.pi * (k + 1) * p
            v = v + self.a[k] * np.cos(w) + self.b[k] * np.sin(w)
        return v

    def __call__(self, p):
        return self.shift + self.scale * self._raw(p)


CURVES = {name: Harmonic(*spec) for name, spec in KEYPOINTS.items()}

JOINTS = ["LeftUpLeg", "LeftLeg", "LeftFoot", "RightUpLeg", "RightLeg", "RightFoot"]


def channels(t):
    """All 24 channels (columns in file order) at times t [s]."""
    env = smooth_step((t - WALK_START_S) / RAMP_S)
    p = STRIDE_HZ * (t - WALK_START_S)
    tau = 2.0 * math.pi
    cols = [
        env * 2.0 * np.cos(tau * (p - 0.3)),                                    # Hips Xposition
        HIP_HEIGHT_CM + env * (-1.5 - 1.5 * np.cos(2 * tau * (p - 0.3))),       # Hips Yposition
        env * -1.0 * np.sin(2 * tau * (p - 0.3)),                               # Hips Zposition
        env * 3.0 * np.cos(tau * (p - 0.17)),                                   # Hips Zrotation (list)
        env * 2.0 * np.cos(2 * tau * (p - 0.45)),                               # Hips Xrotation (tilt)
        env * -5.0 * np.cos(tau * p),                                           # Hips Yrotation (rotation)
    ]
    c = CURVES
    for side, shift, mirror in (("Left", 0.0, -1.0), ("Right", 0.5, 1.0)):
        q = p - shift
        # (Zrotation, Xrotation, Yrotation) per joint
        cols += [mirror * c["hip_add"](q), -c["hip_flex"](q), mirror * c["hip_int"](q)]
        cols += [mirror * c["knee_add"](q), c["knee_flex"](q), mirror * c["knee_int"](q)]
        cols += [mirror * c["ankle_inv"](q), -c["ankle_dorsi"](q), mirror * c["ankle_int"](q)]
        for k in range(len(cols) - 9, len(cols)):
            cols[k] = env * cols[k]
    data = np.stack(cols, axis=1)
    rest = t <= WALK_START_S
    data[rest] = 0.0
    data[rest, 1] = HIP_HEIGHT_CM
    data[np.abs(data) < 5e-7] = 0.0  # no "-0.000000" from the envelope's tails
    return data


def hierarchy_text():
    lines = ["HIERARCHY", "ROOT Hips", "{", "\tOFFSET 0.00 0.00 0.00",
             "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation"]
    for side in ("Left", "Right"):
        chain = [(side + "UpLeg", (LEG_OFFSET_X[side], -PELVIS_DROP, 0.0)),
                 (side + "Leg", (0.0, -THIGH, 0.0)),
                 (side + "Foot", (0.0, -SHANK, 0.0))]
        for depth, (name, off) in enumerate(chain):
            ind = "\t" * (depth + 1)
            lines += [ind + "JOINT " + name, ind + "{", ind + "\tOFFSET %.1f %.1f %.1f" % off,
                      ind + "\tCHANNELS 3 Zrotation Xrotation Yrotation"]
        ind = "\t" * 4
        lines += [ind + "End Site", ind + "{", ind + "\tOFFSET %.1f %.1f %.1f" % (0.0, -FOOT_DROP, FOOT_LEN),
                  ind + "}"]
        for depth in (2, 1, 0):
            lines.append("\t" * (depth + 1) + "}")
    lines.append("}")
    return "\n".join(lines)


# ---------------------------------------------------------------------------------------------------- checking

def parse_bvh(path):
    """Small BVH parser: returns (joints [(name, parent, offset, channels)], end sites, frames, dt, motion)."""
    with open(path) as fh:
        text = fh.read()
    head, sep, motion = text.partition("MOTION")
    assert sep, "no MOTION section"
    tok = head.split()
    assert tok[0] == "HIERARCHY" and tok[1] == "ROOT", "bad header"
    joints, ends, stack, i, last = [], [], [], 1, None
    while i < len(tok):
        w = tok[i]
        if w in ("ROOT", "JOINT"):
            joints.append([tok[i + 1], stack[-1] if stack else None, None, []])
            last, i = ("joint", len(joints) - 1), i + 2
        elif w == "End":
            assert tok[i + 1] == "Site"
            ends.append([stack[-1], None])
            last, i = ("end", len(ends) - 1), i + 2
        elif w == "{":
            stack.append(joints[last[1]][0] if last[0] == "joint" else None)
            i += 1
        elif w == "}":
            stack.pop()
            i += 1
        elif w == "OFFSET":
            off = tuple(float(x) for x in tok[i + 1:i + 4])
            if last[0] == "joint":
                joints[last[1]][2] = off
            else:
                ends[last[1]][1] = off
            i += 4
        elif w == "CHANNELS":
            n = int(tok[i + 1])
            joints[last[1]][3] = tok[i + 2:i + 2 + n]
            i += 2 + n
        else:
            raise ValueError("unexpected token %r" % w)
    assert not stack, "unbalanced braces"
    lines = motion.split("\n")
    assert lines[0].strip() == "" and lines[1].startswith("Frames:") and lines[2].startswith("Frame Time:")
    frames = int(lines[1].split(":")[1])
    dt = float(lines[2].split(":")[1])
    rows = [ln for ln in lines[3:] if ln.strip()]
    n_ch = sum(len(j[3]) for j in joints)
    assert len(rows) == frames, "%d rows for Frames: %d" % (len(rows), frames)
    data = np.array([[float(x) for x in r.split()] for r in rows])
    assert data.shape == (frames, n_ch), "rows of %s numbers, expected %d" % (data.shape, n_ch)
    assert text.endswith("\n") and not text.endswith("\n\n")
    return joints, ends, frames, dt, data


def rot(axis, deg):
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    if axis == "X":
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    if axis == "Y":
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def forward_kinematics(joints, ends, row):
    """World positions of every joint and end site for one frame (intrinsic rotations, listed order)."""
    pose, col = {}, 0
    for name, parent, off, chans in joints:
        R, pos = np.eye(3), np.array(off, dtype=float)
        for ch in chans:
            v = row[col]
            col += 1
            if ch.endswith("position"):
                pos[{"X": 0, "Y": 1, "Z": 2}[ch[0]]] += v
            else:
                R = R @ rot(ch[0], v)
        if parent is None:
            pose[name] = (R, pos)
        else:
            Rp, pp = pose[parent]
            pose[name] = (Rp @ R, pp + Rp @ pos)
    out = {n: p for n, (R, p) in pose.items()}
    for parent, off in ends:
        Rp, pp = pose[parent]
        out[parent + "_end"] = pp + Rp @ np.array(off)
    return out


def check(path):
    joints, ends, frames, dt, data = parse_bvh(path)
    names = [j[0] for j in joints]
    assert names == ["Hips"] + JOINTS, names
    print("%s: %d bytes" % (path, os.path.getsize(path)))
    print("joints %s, %d end sites, %d channels" % (" ".join(names), len(ends), data.shape[1]))
    print("Frames: %d  Frame Time: %g  (%.2f s)" % (frames, dt, (frames - 1) * dt))
    t = np.arange(frames) * dt
    rest = t <= WALK_START_S + 1e-9
    assert np.all(data[rest][:, [0, 2] + list(range(3, 24))] == 0.0) and np.all(data[rest, 1] == HIP_HEIGHT_CM)
    col = 0
    for name, _, _, chans in joints:
        for ch in chans:
            v = data[~rest, col]
            print("  %2d %-10s %-9s  min %10.4f  max %10.4f" % (col, name, ch, v.min(), v.max()))
            col += 1
    # Sign checks with forward kinematics, in the fully ramped part (t >= 3 s).
    k_hs = int(round((WALK_START_S + 2.0 / STRIDE_HZ) * RATE_HZ))       # left heel strike, p = 2
    k_to = int(round((WALK_START_S + 2.62 / STRIDE_HZ) * RATE_HZ))      # left toe-off, p = 2.62
    hs = forward_kinematics(joints, ends, data[k_hs])
    to = forward_kinematics(joints, ends, data[k_to])
    assert hs["LeftFoot"][2] - hs["Hips"][2] > 15.0, "left ankle not ahead of the hips at left heel strike"
    assert hs["RightFoot"][2] - hs["Hips"][2] < -5.0, "right ankle not behind the hips at left heel strike"
    assert to["LeftFoot_end"][1] < to["LeftFoot"][1] - 3.0, "toes not down at toe-off"
    print("left heel strike t=%.2f s: L ankle z %+.1f, R ankle z %+.1f cm (rel. hips)"
          % (t[k_hs], hs["LeftFoot"][2] - hs["Hips"][2], hs["RightFoot"][2] - hs["Hips"][2]))
    low = [min(p[1] for k, p in forward_kinematics(joints, ends, data[i]).items() if k != "Hips")
           for i in range(0, frames, 5)]
    print("lowest joint/end-site height: rest %.2f cm, walking min %.2f max %.2f cm"
          % (low[0], min(low[int(3.0 * RATE_HZ) // 5:]), max(low[int(3.0 * RATE_HZ) // 5:])))


def main():
    n = int(round(DURATION_S * RATE_HZ)) + 1
    t = np.arange(n) / RATE_HZ
    data = channels(t)
    out = os.path.normpath(OUT)
    rows = [" ".join("%.6f" % v for v in r) for r in data]
    text = hierarchy_text() + "\nMOTION\nFrames: %d\nFrame Time: %.2f\n" % (n, 1.0 / RATE_HZ)
    with open(out, "w", newline="\n") as fh:
        fh.write(text + "\n".join(rows) + "\n")
    check(out)
    assert os.path.getsize(out) < 400 * 1024
    for name, h in CURVES.items():
        vals = h(np.array([0.0, 0.5]))
        print("  curve %-11s %d harmonics, value at p=0 %+7.2f, p=0.5 %+7.2f" % (name, len(h.a), vals[0], vals[1]))


if __name__ == "__main__":
    main()
