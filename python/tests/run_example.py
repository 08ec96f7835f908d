#!/usr/bin/python3
"""ctest examples.python_joint_angle: examples/python_joint_angle.py on a small generated walking dataset must
run, print a finite knee flexion RMSE and write a PNG.

Environment: PYTHONPATH=<build>/python, RFULAB_BINARY, RFULAB_SOURCE_DIR (python/tests/CMakeLists.txt).
"""

import math
import os
import re
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from conftest import RFULAB, SOURCE_DIR, tiny_walking_scenario  # noqa: E402


def main():
    with tempfile.TemporaryDirectory() as work:
        scenario = tiny_walking_scenario(os.path.join(work, "tiny.yaml"))
        data = os.path.join(work, "D")
        subprocess.run([RFULAB, "generate", scenario, "--out", data], check=True, capture_output=True)
        png = os.path.join(work, "knee.png")
        r = subprocess.run([sys.executable, os.path.join(SOURCE_DIR, "examples", "python_joint_angle.py"), data,
                            "--out", png], capture_output=True, text=True)
        sys.stdout.write(r.stdout)
        sys.stderr.write(r.stderr)
        if r.returncode != 0:
            return 1
        m = re.search(r"RMSE over walking ([0-9.naif]+) deg", r.stdout)
        if not m or not math.isfinite(float(m.group(1))):
            print("no finite RMSE printed")
            return 1
        with open(png, "rb") as f:
            if f.read(8) != b"\x89PNG\r\n\x1a\n":
                print("not a PNG")
                return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
