"""Communication partners, messages and bytes per rank against the rank count (issue 19).

A simple-cubic stack of spheres (radius 1, gaps of 1e-3, periodic in x and y, on a floor, gravity
on) runs STEPS steps on P = 1..8 oversubscribed ranks, at a fixed problem per rank (weak: the
stack grows along x, PER_RANK grains a rank) and at a fixed total (strong: TOTAL grains). From
profile.json's per_rank (counts, not timings; timings of oversubscribed ranks mean nothing):
partners (max and mean over the ranks), messages and bytes each rank sends per velocity exchange of
the contact solve (one per sweep) and per step in all other exchanges, under parallel.exchange
neighbour and all_to_all.

    .venv/bin/python bench/neighbour_counts.py [--ranks 1,2,3,4,5,6,7,8] [--steps 10]
"""
import argparse
import json
import subprocess
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def scene(work, name, nx, ny, layers, steps, exchange):
    pitch = 2.001
    ijk = np.stack(np.meshgrid(np.arange(nx), np.arange(ny), np.arange(layers), indexing="ij"), -1).reshape(-1, 3)
    pos = (ijk + 0.5) * pitch
    pos[:, 2] = 1.0005 + ijk[:, 2] * pitch
    grains = work / f"{name}.txt"
    np.savetxt(grains, np.column_stack([pos, np.ones(len(pos))]), fmt="%.6f")
    path = work / f"{name}_{exchange}.yaml"
    path.write_text(f"""name: {name}
domain: {{min: [0, 0, 0], max: [{nx * pitch}, {ny * pitch}, {layers * pitch + 10}], periodic: [x, y]}}
gravity: [0, 0, -1]
particles: {{density: 1, file: {grains.name}}}
walls: [{{name: floor, point: [0, 0, 0], normal: [0, 0, 1]}}]
contact: {{friction: 0.5}}
solver: {{tolerance: 1e-4, max_iterations: 200}}
time: {{dt: 0.01, steps: {steps}}}
output: {{every: {steps}}}
parallel: {{exchange: {exchange}}}
""")
    return path, len(pos)


def run(path, ranks, out):
    cmd = ["mpirun", "--oversubscribe", "--allow-run-as-root", "-n", str(ranks), str(ROOT / "build" / "wetcd"),
           "run", str(path), "--output", str(out)]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return json.loads((out / "profile.json").read_text())


def row(label, ranks, n, prof, ref):
    pr = prof["per_rank"]
    ex = max(1, pr["sweep_exchanges"][0])
    steps = prof["steps"]
    partners = np.array(pr["partners"])
    sm = np.array(pr["sweep_messages"]) / ex
    sb = np.array(pr["sweep_bytes"]) / ex
    tm = np.array(pr["step_messages"]) / steps
    tb = np.array(pr["step_bytes"]) / steps
    rm = np.array(ref["per_rank"]["sweep_messages"]) / max(1, ref["per_rank"]["sweep_exchanges"][0])
    rtm = np.array(ref["per_rank"]["step_messages"]) / steps
    return (f"| {label} | {ranks} | {n} | {partners.max()} / {partners.mean():.2f} | {sm.max():.0f} / {sm.mean():.2f} | "
            f"{sb.max():.3g} / {sb.mean():.3g} | {tm.max():.1f} / {tm.mean():.1f} | {tb.max():.3g} / {tb.mean():.3g} | "
            f"{rm.max():.0f} | {rtm.max():.1f} |")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--ranks", default="1,2,3,4,5,6,7,8")
    ap.add_argument("--steps", type=int, default=10)
    ap.add_argument("--per-rank-x", type=int, default=12, help="weak: grains along x per rank")
    ap.add_argument("--ny", type=int, default=12)
    ap.add_argument("--layers", type=int, default=4)
    ap.add_argument("--total-x", type=int, default=48, help="strong: grains along x in all")
    args = ap.parse_args()
    work = Path(tempfile.mkdtemp(prefix="wetcd_nbr_"))
    lines = []
    for label in ("weak", "strong"):
        for ranks in [int(r) for r in args.ranks.split(",")]:
            nx = args.per_rank_x * ranks if label == "weak" else args.total_x
            name = f"{label}{ranks}"
            profs = {}
            for exchange in ("neighbour", "all_to_all"):
                path, n = scene(work, name, nx, args.ny, args.layers, args.steps, exchange)
                profs[exchange] = run(path, ranks, work / f"{name}_{exchange}")
            lines.append(row(label, ranks, n, profs["neighbour"], profs["all_to_all"]))
    print(f"{args.steps} steps, tolerance 1e-4; max / mean over the ranks; per exchange = per sweep")
    print("| problem | ranks | grains | partners | messages per sweep exchange | bytes per sweep exchange "
          "| other messages per step | other bytes per step | all_to_all: messages per sweep exchange "
          "| all_to_all: other messages per step |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for line in lines:
        print(line)


if __name__ == "__main__":
    main()
