#!/usr/bin/env python3
"""Bitwise check of a refactoring: runs a few shipped scenes for a fixed number of steps and
compares series.csv (without wall_seconds) and every dataset of the final checkpoint against
SHA-256 hashes recorded before the change (scripts/bitwise_reference.json).

    .venv/bin/python scripts/check_bitwise.py            # compare
    .venv/bin/python scripts/check_bitwise.py --record   # (re)write the reference

The hashes hold for one binary on one kind of CPU (glibc picks its exp/log/pow by CPU
features) with one BLAS, so the reference names the CPU it was taken on; this is a developer's
tool, not a CI test. The BLAS is Debian's alternative libblas.so.3: the reference BLAS (netlib)
here. Installing a package that brings OpenBLAS (yade does) switches it, and the pressure
solve's dot products then change input/imbibition_front.yaml's liquid state in the last bits
(6 hashes; measured 2026-12-21); `update-alternatives --set libblas.so.3-x86_64-linux-gnu
/usr/lib/x86_64-linux-gnu/blas/libblas.so.3` (and liblapack.so.3) switches it back. Exit code 0
when every hash agrees, 1 otherwise.
"""
import argparse
import csv
import hashlib
import io
import json
import pathlib
import subprocess
import sys
import tempfile

import h5py
import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
REFERENCE = ROOT / "scripts" / "bitwise_reference.json"
CASES = [
    # name, scene, steps, ranks, overrides
    ("deposition_200", "input/deposition.yaml", 200, 1, []),
    ("shear_cell_small_200_r1", "tests/scenes/shear_cell_small.yaml", 200, 1, []),
    ("shear_cell_small_200_r2", "tests/scenes/shear_cell_small.yaml", 200, 2, []),
    ("imbibition_front_50", "input/imbibition_front.yaml", 50, 1, []),
    # the pendular branches the scenes above leave out: film flow and the other rules
    ("shear_small_kappa1_100", "tests/scenes/shear_cell_small.yaml", 100, 1, ["liquid.kappa=1"]),
    ("shear_small_kappa_inf_100_r2", "tests/scenes/shear_cell_small.yaml", 100, 2, ["liquid.kappa=.inf"]),
    ("shear_small_equal_100", "tests/scenes/shear_cell_small.yaml", 100, 1, ["liquid.redistribution=equal"]),
    ("shear_small_pressure_100", "tests/scenes/shear_cell_small.yaml", 100, 1, ["liquid.redistribution=pressure"]),
    ("shear_small_distance_100_r2", "tests/scenes/shear_cell_small.yaml", 100, 2, ["liquid.redistribution=distance"]),
]


def cpu_model():
    for line in pathlib.Path("/proc/cpuinfo").read_text().splitlines():
        if line.startswith("model name"):
            return line.split(":", 1)[1].strip()
    return "unknown"


# Left out of the series hash: wall_seconds (a clock), and the columns added on 2026-12-20 (issue 16:
# the stopping criterion) and 2026-12-21 (issue 16: the dt bound's step_displacement and
# displacement_exceeded; issue 15: neighbour_rebuilds, the Verlet list), so that the reference
# recorded before them still checks every older column.
UNHASHED_COLUMNS = {"wall_seconds", "constraint_violation", "capped_steps", "step_displacement",
                    "displacement_exceeded", "neighbour_rebuilds"}


def series_hash(path):
    rows = list(csv.reader(path.open()))
    drop = {k for k, name in enumerate(rows[0]) if name in UNHASHED_COLUMNS}
    out = io.StringIO()
    for r in rows:
        out.write(",".join(v for k, v in enumerate(r) if k not in drop) + "\n")
    return hashlib.sha256(out.getvalue().encode()).hexdigest()


def checkpoint_hashes(path):
    hashes = {}

    def visit(name, obj):
        if isinstance(obj, h5py.Dataset):
            data = obj[()]
            if isinstance(data, np.ndarray):
                blob = data.dtype.str.encode() + repr(data.shape).encode() + data.tobytes()
            else:
                blob = repr(data).encode()
            hashes[name] = hashlib.sha256(blob).hexdigest()

    with h5py.File(path, "r") as f:
        f.visititems(visit)
    return hashes


def run_case(scene, steps, ranks, overrides, out):
    cmd = [str(ROOT / "build" / "wetcd"), "run", str(ROOT / scene), "--output", str(out),
           "--set", f"time.steps={steps}", "--set", "output.checkpoint_every=0"]
    for o in overrides:
        cmd += ["--set", o]
    if ranks > 1:
        cmd = ["mpirun", "--oversubscribe", "--allow-run-as-root", "-n", str(ranks)] + cmd
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, cwd=ROOT)
    checkpoint = out / f"checkpoint_{steps:08d}.h5"
    return {"series.csv": series_hash(out / "series.csv"), "checkpoint": checkpoint_hashes(checkpoint)}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--record", action="store_true", help="write the reference instead of comparing")
    args = ap.parse_args()
    results = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name, scene, steps, ranks, overrides in CASES:
            print(f"{name}: {scene}, {steps} steps, {ranks} rank(s) {' '.join(overrides)}", flush=True)
            results[name] = run_case(scene, steps, ranks, overrides, pathlib.Path(tmp) / name)
    if args.record:
        REFERENCE.write_text(json.dumps({"cpu": cpu_model(), "cases": results}, indent=1, sort_keys=True) + "\n")
        print(f"reference written to {REFERENCE}")
        return 0
    ref = json.loads(REFERENCE.read_text())
    if ref["cpu"] != cpu_model():
        print(f"note: the reference was taken on '{ref['cpu']}', this is '{cpu_model()}'")
    bad = 0
    for name, got in results.items():
        want = ref["cases"][name]
        if got["series.csv"] != want["series.csv"]:
            print(f"{name}: series.csv differs"); bad += 1
        for ds in sorted(set(want["checkpoint"]) | set(got["checkpoint"])):
            if want["checkpoint"].get(ds) != got["checkpoint"].get(ds):
                print(f"{name}: checkpoint dataset /{ds} differs"); bad += 1
    n = sum(1 + len(r["checkpoint"]) for r in results.values())
    print(f"{n - bad} of {n} hashes agree")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
