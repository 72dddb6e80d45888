#!/usr/bin/env python3
"""Peak resident memory per grain, dry and with the pendular model (the bytes_per_grain of the
liquid-model registry, docs/VALIDATION.md "Input limits"): a dense packing (radii grown to solid
fraction 0.55) between two walls, periodic in x and y, 20 steps, at two sizes; with the pendular
model Wc = 0.01 in the films, so that every contact holds a bridge. The bytes per grain are the
difference of the peak RSS (/usr/bin/time -v) between the two sizes over the difference in grains.

    .venv/bin/python bench/memory_per_grain.py            # 2000 and 20000 grains
"""
import argparse
import math
import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def scene(count: int, liquid: bool) -> str:
    # The box holds `count` grains of radius 0.5 at solid fraction 0.55; they are placed at
    # radius 0.3 and grown.
    side = math.sqrt(count * 4.0 / 3.0 * math.pi * 0.125 / 0.55 / 20.0)
    text = f"""name: memory_{'pendular' if liquid else 'dry'}_{count}
domain: {{min: [0, 0, 0], max: [{side:.3f}, {side:.3f}, 20], periodic: [x, y]}}
particles:
  density: 1
  generate: {{count: {count}, radius: 0.3, solid_fraction: 0.55, seed: 5}}
walls:
  - {{name: floor, point: [0, 0, 0], normal: [0, 0, 1]}}
  - {{name: lid, point: [0, 0, 20], normal: [0, 0, -1]}}
contact: {{friction: 0.3}}
solver: {{tolerance: 1e-3, max_iterations: 100}}
time: {{dt: 0.01, steps: 20}}
output: {{every: 10, snapshot_every: 0, checkpoint_every: 0}}
"""
    return text + ("liquid: {model: pendular, content: 0.01}\n" if liquid else "")


def peak_rss_kb(exe: Path, text: str, work: Path, name: str) -> int:
    path = work / f"{name}.yaml"
    path.write_text(text)
    proc = subprocess.run(["/usr/bin/time", "-v", str(exe), "run", str(path), "--output", str(work / name)],
                          capture_output=True, text=True, check=True)
    return int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", proc.stderr).group(1))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--counts", type=int, nargs=2, default=[2000, 20000])
    ap.add_argument("--exe", type=Path, default=ROOT / "build" / "wetcd")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        rss = {(n, liquid): peak_rss_kb(args.exe, scene(n, liquid), work, f"{'p' if liquid else 'd'}{n}")
               for n in args.counts for liquid in (False, True)}
    a, b = args.counts
    for liquid in (False, True):
        print(f"{'pendular' if liquid else 'dry':9s}: peak RSS {rss[(a, liquid)] / 1024:.1f} MB at {a} grains, "
              f"{rss[(b, liquid)] / 1024:.1f} MB at {b}: "
              f"{(rss[(b, liquid)] - rss[(a, liquid)]) * 1024 / (b - a):.0f} bytes a grain")
    extra = ((rss[(b, True)] - rss[(a, True)]) - (rss[(b, False)] - rss[(a, False)])) * 1024 / (b - a)
    print(f"the pendular model adds {extra:.0f} bytes a grain to the dry state's")
    return 0


if __name__ == "__main__":
    sys.exit(main())
