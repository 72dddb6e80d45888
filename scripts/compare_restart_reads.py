#!/usr/bin/env python3
"""Restarts of this build against another (a build from before a change to the checkpoint
reader, e.g. main's): for each scene, checkpoints written on Q = 1, 2, 3 ranks are restarted on
P = 1, 2, 3 ranks by both executables; series.csv (but wall_seconds) and every dataset of the
final checkpoint must be identical bit for bit for every (Q, P). A developer's tool (issue 19:
the checkpoint read in blocks must restart exactly as the whole read did), not a CI test.

    .venv/bin/python scripts/compare_restart_reads.py --reference /path/to/old/wetcd [--exe build/wetcd]

Exit code 0 when every pair agrees, 1 otherwise.
"""
import argparse
import csv
import pathlib
import shutil
import subprocess
import sys
import tempfile

import h5py
import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
MPIRUN = shutil.which("mpirun")
# scene, steps (a checkpoint at the half), overrides: a dry pour onto a floor, the pendular shear
# cell (bridges, films, glued rough walls, a stress lid), a closed box of stress walls (the
# total grain mass and the walled sample's sums, formed from the blocks)
CASES = [
    ("input/deposition.yaml", 40, ["particles.generate.count=600"]),
    ("tests/scenes/shear_cell_small.yaml", 40, []),
    ("tests/scenes/triaxial_small.yaml", 40, []),
]


def run(exe, ranks, args):
    command = [str(exe), *map(str, args)]
    if ranks > 1:
        command = [MPIRUN, "--oversubscribe", "--allow-run-as-root", "-n", str(ranks), *command]
    proc = subprocess.run(command, capture_output=True, text=True, stdin=subprocess.DEVNULL)
    if proc.returncode != 0:
        sys.exit(f"{' '.join(command)} exited {proc.returncode}:\n{proc.stderr[-2000:]}")


def datasets(path):
    out = {}
    with h5py.File(path, "r") as f:
        f.visititems(lambda name, obj: out.__setitem__(name, obj[()]) if isinstance(obj, h5py.Dataset) else None)
    return out


def series(out):
    with open(out / "series.csv") as f:
        rows = list(csv.DictReader(f))
    return [{k: v for k, v in row.items() if k != "wall_seconds"} for row in rows]


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--reference", required=True, type=pathlib.Path, help="the other wetcd executable")
    parser.add_argument("--exe", type=pathlib.Path, default=ROOT / "build" / "wetcd")
    args = parser.parse_args()
    failures = 0
    with tempfile.TemporaryDirectory(prefix="wetcd_restart_reads_") as tmp:
        tmp = pathlib.Path(tmp)
        for scene, steps, overrides in CASES:
            sets = [a for o in [*overrides, f"time.steps={steps}", f"output.checkpoint_every={steps // 2}"]
                    for a in ("--set", o)]
            stem = pathlib.Path(scene).stem
            for writers in (1, 2, 3):
                written = tmp / f"{stem}_w{writers}"
                run(args.exe, writers, ["run", ROOT / scene, "--output", written, *sets])
                checkpoint = written / f"checkpoint_{steps // 2:08d}.h5"
                for readers in (1, 2, 3):
                    outs = []
                    for name, exe in (("new", args.exe), ("reference", args.reference)):
                        out = tmp / f"{stem}_w{writers}_r{readers}_{name}"
                        run(exe, readers, ["run", ROOT / scene, "--output", out, *sets, "--restart", checkpoint])
                        outs.append(out)
                    a = datasets(outs[0] / f"checkpoint_{steps:08d}.h5")
                    b = datasets(outs[1] / f"checkpoint_{steps:08d}.h5")
                    differ = sorted(k for k in a.keys() | b.keys()
                                    if k not in a or k not in b or a[k].tobytes() != b[k].tobytes()
                                    or a[k].shape != b[k].shape)
                    if series(outs[0]) != series(outs[1]):
                        differ.append("series.csv")
                    print(f"{scene} written on {writers}, restarted on {readers}: "
                          f"{len(a)} datasets, {len(series(outs[0]))} series rows: "
                          f"{'identical' if not differ else 'DIFFER: ' + ', '.join(differ)}", flush=True)
                    failures += bool(differ)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
