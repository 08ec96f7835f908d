#!/usr/bin/python3
"""scripts/make-activity-mot against its own documented answers: each activity's file has the header counts
it declares, reaches the cited peak angles (docs/activities.md), closes each cycle at its first pose, and the
walking kind reads it, reproducing the file (rfulab generate; its angles at the file's rows).

usage: /usr/bin/python3 tests/scripts/activity_mot_test.py <repo-root> <rfulab binary>
"""

import csv
import json
import os
import subprocess
import sys
import tempfile

# activity: {column: (min, max)} in the file's convention (knee_angle_r negative = flexion), degrees.
PEAKS = {
    "running": {"hip_flexion_r": (-10, 45), "knee_angle_r": (-100, -10), "ankle_angle_r": (-20, 20)},
    "squat": {"hip_flexion_r": (0, 95), "knee_angle_r": (-100, 0), "ankle_angle_r": (0, 25)},
    "sit_to_stand": {"hip_flexion_r": (0, 99.8), "knee_angle_r": (-90, 0), "ankle_angle_r": (0, 15)},
    "stair_ascent": {"hip_flexion_r": (-5, 65), "knee_angle_r": (-95, -5), "ankle_angle_r": (-20, 15)},
}


def read_mot(path):
    with open(path, encoding="utf-8") as f:
        lines = f.read().splitlines()
    end = lines.index("endheader")
    header = dict(l.split("=", 1) for l in lines[:end] if "=" in l)
    cols = lines[end + 1].split("\t")
    rows = [[float(v) for v in l.split("\t")] for l in lines[end + 2:] if l.strip()]
    return header, cols, rows


def main(root, rfulab):
    script = os.path.join(root, "scripts", "make-activity-mot")
    failures = []
    with tempfile.TemporaryDirectory() as tmp:
        for activity, peaks in PEAKS.items():
            mot = os.path.join(tmp, activity + ".mot")
            subprocess.run(["/usr/bin/python3", script, activity, "--out", mot], check=True,
                           stdout=subprocess.DEVNULL)
            header, cols, rows = read_mot(mot)
            if int(header["nRows"]) != len(rows) or int(header["nColumns"]) != len(cols):
                failures.append(f"{activity}: header says {header['nRows']} x {header['nColumns']}, "
                                f"file has {len(rows)} x {len(cols)}")
            if header.get("inDegrees") != "yes":
                failures.append(f"{activity}: inDegrees {header.get('inDegrees')}")
            for col, (lo, hi) in peaks.items():
                v = [r[cols.index(col)] for r in rows]
                if abs(min(v) - lo) > 0.5 or abs(max(v) - hi) > 0.5:
                    failures.append(f"{activity}: {col} from {min(v):.2f} to {max(v):.2f}, expected {lo} to {hi}")
            if activity != "sit_to_stand":
                first, last = rows[0][1:], rows[-1][1:]
                k = cols.index("pelvis_tx") - 1
                if any(abs(a - b) > 1e-6 for i, (a, b) in enumerate(zip(first, last)) if i != k):
                    failures.append(f"{activity}: the last row is not the first pose")
            # The walking kind takes it and reproduces it at the file's rows (10 ms, as the IMUs here).
            scen = os.path.join(tmp, activity + ".yaml")
            with open(scen, "w", encoding="utf-8") as f:
                f.write(f"kind: walking\nseed: 1\nsubjects: 1\ntrials: 1\nimu: {{preset: ideal, sample_period_ms: 10}}\n"
                        f"walking: {{static_s: 2, functional_s: 3, hip_abduction_s: 3, transition_s: 1, "
                        f"motion_file: {activity}.mot}}\n")
            out = os.path.join(tmp, "d_" + activity)
            p = subprocess.run([rfulab, "generate", scen, "--out", out], capture_output=True, text=True)
            if p.returncode != 0:
                failures.append(f"{activity}: rfulab generate: {p.stderr.strip()}")
                continue
            with open(os.path.join(out, "manifest.json"), encoding="utf-8") as f:
                m = json.load(f)
            tid = m["trials"][0]["id"]
            with open(os.path.join(out, "trials", tid, "phases.csv"), encoding="utf-8") as f:
                walk = [r for r in csv.DictReader(f) if r["phase"] == "walking"][0]
            a = float(walk["t_start_s"])
            with open(os.path.join(out, "trials", tid, "angles.csv"), encoding="utf-8") as f:
                angles = list(csv.DictReader(f))
            knee = {round((float(r["t_s"]) - a) * 100): float(r["knee_flexion_deg"]) for r in angles
                    if -1e-9 <= float(r["t_s"]) - a <= rows[-1][0] + 1e-9}
            worst = max(abs(knee[i] + rows[i][cols.index("knee_angle_r")]) for i in range(len(rows)))
            if len(knee) != len(rows) or worst > 1e-4:  # the file's 6 decimals
                failures.append(f"{activity}: {len(knee)} of {len(rows)} rows, knee off by {worst:.2e} deg")
    for f in failures:
        print("FAIL", f)
    if failures:
        return 1
    print(f"activity_mot: {len(PEAKS)} activities, peaks, header and reproduction as documented")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2]))
