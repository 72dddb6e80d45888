#!/usr/bin/env python3
"""Time per step and the neighbour search's share at several Verlet skins (contact.verlet_skin).

Runs one scene once per skin (one run at a time, one rank), reads profile.json (seconds per
stage) and series.csv, checks that every physics column of the series is the skin-0 run's bit for
bit, and prints a markdown table: steps, wall seconds of the stages, seconds per step, the
neighbour_search stage's seconds and share (wall clock, profile.json), the process's CPU seconds (user + sys: on
a shared machine the wall clock also counts the waits for a core), the full searches (series column neighbour_rebuilds)
and the mean steps between them.

    .venv/bin/python bench/verlet_skin.py input/deposition.yaml --steps 400 --skins 0,0.2,0.5
    .venv/bin/python bench/verlet_skin.py input/deposition.yaml --steps 800 --set solver.tolerance=1e-2 \\
        --set particles.generate.count=10000 --set "domain.max=[60,60,70]" \\
        --set "particles.generate.region_max=[60,60,46.658]"      # the 10k deposition of bench/tradeoff.py
    .venv/bin/python bench/verlet_skin.py SCENE --restart CHECKPOINT --steps N   # from a prepared packing

With --restart every run continues the same checkpoint (the skin is not in the physics
fingerprint), so a packing generated once serves all skins.
"""
from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "postproc"))
from wetcd_post.series import read_series  # noqa: E402

NOT_PHYSICS = {"wall_seconds", "migrated", "neighbour_rebuilds"}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scene")
    ap.add_argument("--exe", default=str(ROOT / "build" / "wetcd"))
    ap.add_argument("--steps", type=int, required=True, help="time.steps (the checkpoint's step plus more with --restart)")
    ap.add_argument("--skins", default="0,0.2,0.5", help="contact.verlet_skin values, smallest radii")
    ap.add_argument("--set", action="append", default=[], help="more KEY=VALUE overrides")
    ap.add_argument("--restart", default="", help="checkpoint every run continues")
    ap.add_argument("--workdir", default="/tmp/wetcd_verlet_skin")
    a = ap.parse_args()
    rows, reference = [], None
    for skin in a.skins.split(","):
        out = Path(a.workdir) / f"skin_{skin}"
        out.mkdir(parents=True, exist_ok=True)
        for f in out.glob("*"):
            f.unlink()
        cmd = [a.exe, "run", a.scene, "--output", str(out), "--set", f"time.steps={a.steps}",
               "--set", f"contact.verlet_skin={skin}", "--set", "output.snapshot_every=0",
               "--set", "output.checkpoint_every=0"]
        for s in a.set:
            cmd += ["--set", s]
        if a.restart:
            cmd += ["--restart", a.restart]
        t0 = time.monotonic()
        c0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        elapsed = time.monotonic() - t0
        c1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (c1.ru_utime - c0.ru_utime) + (c1.ru_stime - c0.ru_stime)
        prof = json.loads((out / "profile.json").read_text())
        series = read_series(out)
        if reference is None:
            reference = series
        same = all(series[c].tobytes() == reference[c].tobytes() for c in reference if c not in NOT_PHYSICS)
        steps = prof["steps"]
        stages = sum(prof["stages"].values())
        search = prof["stages"].get("neighbour_search", 0.0)
        rebuilds = int(series["neighbour_rebuilds"][1:].sum())
        rows.append((skin, steps, elapsed, stages, stages / steps, search, search / stages, search / steps, rebuilds,
                     steps / max(rebuilds, 1), prof["stages"].get("contact_solve", 0.0), same, cpu))
        print(f"skin {skin}: done in {elapsed:.1f} s", file=sys.stderr, flush=True)
    print("| skin (r_min) | steps | process s | process CPU s | stages s | s / step | neighbour_search s | share | ms / step "
          "| full searches | steps per search | contact_solve s | same run as skin 0 |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r[0]} | {r[1]} | {r[2]:.1f} | {r[12]:.1f} | {r[3]:.2f} | {r[4]:.4f} | {r[5]:.2f} | {100 * r[6]:.1f} % | "
              f"{1000 * r[7]:.2f} | {r[8]} | {r[9]:.1f} | {r[10]:.2f} | {'yes' if r[11] else 'NO'} |")
    return 0 if all(r[11] for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
