"""Strong scaling 1 -> 2 ranks of a dense packing under gravity, and the communication per step.

A simple-cubic stack of N spheres (radius 1, gaps of 1e-3, periodic in x and y, on a floor)
runs STEPS steps at tolerance 1e-4 on 1 and on 2 ranks. From profile.json and series.csv:
seconds per step, NLGS sweeps per step (the block Gauss-Seidel's extra sweeps), bytes and
messages sent between ranks per step and rank.

    .venv/bin/python bench/scaling.py [--n 100000] [--steps 20] [--layers 10]
"""
import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "postproc"))
from wetcd_post.series import read_series  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=100000)
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--layers", type=int, default=10)
    ap.add_argument("--ranks", default="1,2")
    ap.add_argument("--skin", type=float, default=1.0, help="parallel.skin (ghost depth beyond the range, in R)")
    args = ap.parse_args()
    side = int(round((args.n / args.layers) ** 0.5))
    n = side * side * args.layers
    pitch = 2.001
    work = Path(tempfile.mkdtemp(prefix="wetcd_scaling_"))
    ijk = np.stack(np.meshgrid(np.arange(side), np.arange(side), np.arange(args.layers), indexing="ij"), -1).reshape(-1, 3)
    pos = (ijk + 0.5) * pitch
    pos[:, 2] = 1.0005 + ijk[:, 2] * pitch
    np.savetxt(work / "grains.txt", np.column_stack([pos, np.ones(n)]), fmt="%.6f")
    length = side * pitch
    (work / "scene.yaml").write_text(f"""name: scaling
domain: {{min: [0, 0, 0], max: [{length}, {length}, {args.layers * pitch + 10}], periodic: [x, y]}}
gravity: [0, 0, -1]
particles: {{density: 1, file: grains.txt}}
walls: [{{name: floor, point: [0, 0, 0], normal: [0, 0, 1]}}]
contact: {{friction: 0.5}}
solver: {{tolerance: 1e-4, max_iterations: 200}}
time: {{dt: 0.01, steps: {args.steps}}}
output: {{every: 1}}
parallel: {{skin: {args.skin}}}
""")
    rows = []
    for ranks in [int(r) for r in args.ranks.split(",")]:
        out = work / f"r{ranks}"
        cmd = ["mpirun", "--oversubscribe", "--allow-run-as-root", "-n", str(ranks), str(ROOT / "build" / "wetcd"),
               "run", str(work / "scene.yaml"), "--output", str(out)]
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        prof = json.loads((out / "profile.json").read_text())
        s = read_series(out)
        seconds = sum(prof["stages"].values()) / prof["steps"]
        rows.append((ranks, seconds, s["iterations"][1:].mean(), s["contacts"][-1],
                     prof["bytes_sent"] / prof["steps"] / ranks, prof["messages_sent"] / prof["steps"] / ranks))
    print(f"{n} grains, {args.steps} steps, tolerance 1e-4, skin {args.skin} R")
    print("| ranks | s/step | sweeps/step | contacts | bytes/step/rank | messages/step/rank | efficiency |")
    print("|---:|---:|---:|---:|---:|---:|---:|")
    for ranks, sec, sweeps, contacts, b, m in rows:
        eff = rows[0][1] / (ranks * sec)
        print(f"| {ranks} | {sec:.3f} | {sweeps:.1f} | {contacts:.0f} | {b:.3g} | {m:.3g} | {eff:.2f} |")


if __name__ == "__main__":
    main()
