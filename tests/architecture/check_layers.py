#!/usr/bin/python3
"""Checks the include layering of the libraries (docs/architecture.md).

usage: /usr/bin/python3 tests/architecture/check_layers.py <repo-root>

(a) simgen's folders: a file in simgen/{include/simgen,src}/<folder>/ includes simgen headers of its own folder
    and of the folders below it only (core < sensors < motion < output < scenario < kinds < the top,
    simgen/generate.h); the scenario reader (simgen/src/scenario/) never includes MuJoCo.
(b) the libraries: rfu includes no other rfulab library and never MuJoCo; dataset only rfu; eval only rfu and
    dataset; estimate/ no study, simgen or cli; no library outside simgen includes MuJoCo.
Prints `path:line: message` for each breach; exit 1 if any, else 0 with a one-line summary. Standard library only.
"""

import os
import re
import sys

LAYERS = ["core", "sensors", "motion", "output", "scenario", "kinds"]
ALLOWED = {  # folder -> the simgen folders it may include
    "core": {"core"},
    "sensors": {"core", "sensors"},
    "motion": {"core", "motion"},
    "output": {"core", "sensors", "motion", "output"},
    "scenario": {"core", "sensors", "motion", "scenario"},
    "kinds": {"core", "sensors", "motion", "output", "scenario", "kinds"},
    "": set(LAYERS) | {""},  # the top
}
INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]([^">]+)[">]')
LIBRARIES = {  # library folder -> rfulab include prefixes it must not use
    "rfu": ("dataset/", "simgen/", "eval/", "estimate/", "study/", "bench/"),
    "dataset": ("simgen/", "eval/", "estimate/", "study/", "bench/"),
    "eval": ("simgen/", "estimate/", "study/", "bench/"),
    "estimate": ("simgen/", "study/", "bench/"),
}


def sources(root, top):
    for dp, _, files in os.walk(os.path.join(root, top)):
        for f in sorted(files):
            if f.endswith((".h", ".cc")):
                yield os.path.join(dp, f)


def includes(path):
    with open(path, encoding="utf-8") as f:
        for n, line in enumerate(f, 1):
            m = INCLUDE.match(line)
            if m:
                yield n, m.group(1)


def simgen_folder(root, path):
    rel = os.path.relpath(path, os.path.join(root, "simgen"))
    parts = rel.split(os.sep)
    base = parts[2:] if parts[0] == "include" else parts[1:]
    return base[0] if len(base) > 1 else ""


def main(root):
    bad = []
    checked = 0
    for path in sources(root, "simgen"):
        folder = simgen_folder(root, path)
        if folder not in ALLOWED:
            bad.append(f"{path}:1: folder '{folder}' is not a layer of simgen ({', '.join(LAYERS)})")
            continue
        checked += 1
        own_src = os.path.join(root, "simgen", "src")
        for n, inc in includes(path):
            if inc.startswith("mujoco/") and folder == "scenario" and path.startswith(own_src):
                bad.append(f"{path}:{n}: the scenario reader includes MuJoCo ({inc})")
            target = None
            if inc.startswith("simgen/"):
                rest = inc[len("simgen/"):].split("/")
                target = rest[0] if len(rest) > 1 else ""
            elif "/" in inc and inc.split("/")[0] in LAYERS and os.path.exists(os.path.join(own_src, inc)):
                target = inc.split("/")[0]  # a private header of simgen/src
            if target is not None and target not in ALLOWED[folder]:
                bad.append(f"{path}:{n}: simgen/{folder or '(top)'} includes {inc} "
                           f"(a layer above it: {folder or '(top)'} may include {', '.join(sorted(ALLOWED[folder]))})")
    for lib, banned in LIBRARIES.items():
        for path in sources(root, lib):
            checked += 1
            for n, inc in includes(path):
                if inc.startswith(banned) or inc.startswith("mujoco/"):
                    bad.append(f"{path}:{n}: {lib} includes {inc}")
    for line in bad:
        print(line)
    if bad:
        return 1
    print(f"check_layers: {checked} files, layering holds")
    return 0


if __name__ == "__main__":
    sys.exit(main(os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else ".")))
