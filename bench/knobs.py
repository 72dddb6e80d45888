#!/usr/bin/env python3
"""The cost of every knob (issue 16): each accuracy knob changed on its own against a reference
run, on the deposition (dry), the plane shear cell (pendular) and the imbibition front (pressure).

For each scene the reference is the scene at `accuracy=reference` (its own solver keys removed,
so that the preset decides them). Each variant is the scene at its shipped settings (balanced)
with one knob changed, or with a whole preset. Every run of a scene starts from the same grains:
for the imbibition front (fixed grains) the packing is generated once and written to a grains file,
so that no run pays its packing generator (66 CPU s); the generators of the other two scenes are
cheap and deterministic, so their runs start from bit-for-bit the same grains too.
The runs are shortened (--scale multiplies the steps):

  deposition        400 steps (t = 8: landed, settling); floor force, mean over the last 10 % of
                    the time, and the largest overlap
  shear_cell        2000 steps (shear strain 1); the lid's effective friction mu_eff = F_x / F_z
                    (snapshots of the second half) and the diffusion coefficient D of the wet zone
                    (wetcd_post.liquid.directory_diffusion, 20 bins)
  imbibition_front  600 steps (t = 12000); the front height against time (largest difference from
                    the reference over the series rows) and the liquid volume at the end
  funicular_lid     100 steps (input/funicular_lid.yaml: funicular liquid on 600 grains settling under
                    a stress lid, the network rebuilt as they move); the liquid's force on the grains
                    at the end and the lid's position against time (largest difference / R)
  morphology        700 steps (input/morphology.yaml, condensation on 2000 fixed grains to Wc = 0.071);
                    the share of the liquid held by clusters rather than bridges at the end and the
                    liquid content at which the first cluster forms
  trimer            1600 steps, as shipped (input/trimer.yaml: condensation on three fixed grains);
                    the liquid volume per 3 R^3 when the trimer forms and the bridges' pressure
                    just before (Fig. 13)

A knob that changes time.dt keeps the end time and the output times. The cost of a run is its
wall time, with the two stages of profile.json that took the most of it; the error of a
quantity is its relative difference from the reference run (the front: in units of R).

    .venv/bin/python bench/knobs.py                    # every scene, two runs at a time
    .venv/bin/python bench/knobs.py --scenes shear_cell --jobs 1

Writes bench/results/knobs.csv and bench/results/knobs.png (error against wall time, one panel
per scene, the Pareto front of each drawn as a line) and prints a markdown table.
"""
from __future__ import annotations

import argparse
import concurrent.futures as futures
import csv
import json
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import h5py
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "postproc"))
from wetcd_post.series import read_series  # noqa: E402


@dataclass
class Variant:
    label: str                 # as printed in the table
    knob: str                  # the knob it varies ("preset" for a whole preset)
    sets: list = field(default_factory=list)
    dt_factor: float = 1.0     # time.dt multiplied by this, the steps divided by it


@dataclass
class SceneBench:
    name: str
    file: str
    steps: int
    dt: float
    every: int                 # series row every so many steps at the shipped dt
    snapshot_every: int        # 0: none
    variants: list
    radius: float = 1.0        # length unit of the front's error
    fixed_grains: bool = False # runs start from one grains file (the generator is costly)
    headline: str = ""         # the error plotted


# Removes the scene's own solver keys so that the preset (or the default) decides them.
FREE_SOLVER = ["solver.tolerance=null", "solver.max_iterations=null"]


def preset_variants(extra: list) -> list:
    """The reference run and the other two presets, each with the sets `extra`."""
    return [Variant(p, "preset", [f"accuracy={p}"] + extra) for p in ("reference", "balanced", "fast")]


def dt_variants(*factors: float) -> list:
    return [Variant(f"dt x {f:g}" if f > 1 else f"dt / {1 / f:g}", "time.dt", [], f) for f in factors]


DEPOSITION = SceneBench(
    name="deposition", file="input/deposition.yaml", steps=400, dt=0.02, every=1, snapshot_every=0,
    headline="floor_force",
    variants=preset_variants(FREE_SOLVER) + [
        Variant("shipped (tolerance 1e-4, cap 500)", "scene", []),
        Variant("tolerance 1e-3", "solver.tolerance", ["solver.tolerance=1e-3"]),
        Variant("tolerance 1e-5", "solver.tolerance", ["solver.tolerance=1e-5", "solver.max_iterations=1000"]),
        Variant("criterion violation 1e-4", "solver.criterion",
                ["solver.criterion=violation", "solver.violation_tolerance=1e-4"]),
    ] + dt_variants(2.0, 0.5))

SHEAR_CELL = SceneBench(
    name="shear_cell", file="input/shear_cell.yaml", steps=2000, dt=0.01, every=20, snapshot_every=100,
    headline="mu_eff",
    variants=preset_variants(FREE_SOLVER) + [
        Variant("shipped (tolerance 1e-3, cap 100)", "scene", []),
        Variant("tolerance 1e-2", "solver.tolerance", ["solver.tolerance=1e-2"]),
        Variant("tolerance 1e-4, cap 300", "solver.tolerance", ["solver.tolerance=1e-4", "solver.max_iterations=300"]),
        Variant("criterion violation 1e-4", "solver.criterion",
                ["solver.criterion=violation", "solver.violation_tolerance=1e-4"]),
    ] + dt_variants(2.0, 0.5) + [
        Variant("bridge law table", "liquid.bridge_force", ["liquid.bridge_force=table"]),
        Variant("kappa 1", "liquid.kappa", ["liquid.kappa=1"]),
        Variant("kappa inf", "liquid.kappa", ["liquid.kappa=.inf"]),
    ])

IMBIBITION = SceneBench(
    name="imbibition_front", file="input/imbibition_front.yaml", steps=600, dt=20, every=20, snapshot_every=0,
    radius=1.01, fixed_grains=True, headline="front",
    variants=preset_variants([]) + [
        Variant("pressure tolerance 1e-6", "liquid.pressure_tolerance", ["liquid.pressure_tolerance=1e-6"]),
        Variant("pressure tolerance 1e-8", "liquid.pressure_tolerance", ["liquid.pressure_tolerance=1e-8"]),
        Variant("pressure tolerance 1e-10", "liquid.pressure_tolerance", ["liquid.pressure_tolerance=1e-10"]),
        Variant("substep fill 1", "liquid.substep_fill", ["liquid.substep_fill=1"]),
        Variant("substep fill 0.125", "liquid.substep_fill", ["liquid.substep_fill=0.125"]),
        Variant("substep fill 0.03125", "liquid.substep_fill", ["liquid.substep_fill=0.03125"]),
    ] + dt_variants(2.0, 0.5))

# The trimer study of the funicular model: fixed grains, so no solver key matters; the presets
# govern nothing the scene uses (it sets its bridge law itself), and the time step sets how much
# liquid condenses between two relaxations of the criteria.
TRIMER = SceneBench(
    name="trimer", file="input/trimer.yaml", steps=1600, dt=1, every=1, snapshot_every=0, headline="v_form",
    variants=preset_variants([]) + dt_variants(2.0, 0.5, 0.25))

# Funicular liquid on moving grains under a stress lid: the one shipped scene whose pore network
# follows the grains, so the one where liquid.delaunay_tolerance (when the network is rebuilt)
# acts. 100 steps: the packing settles under the lid (its first 80 steps cap at the scene's 2000
# sweeps) with 1 trimer and about 1990 bridges throughout, and the network is rebuilt about 40 times.
FUNICULAR_LID = SceneBench(
    name="funicular_lid", file="input/funicular_lid.yaml", steps=100, dt=0.05, every=10, snapshot_every=0, radius=0.5,
    headline="liquid_force",
    variants=preset_variants(FREE_SOLVER) + [
        Variant("shipped (tolerance 1e-6, cap 2000)", "scene", []),
        Variant("delaunay tolerance 1e-2", "liquid.delaunay_tolerance", ["liquid.delaunay_tolerance=1e-2"]),
        Variant("delaunay tolerance 1e-4", "liquid.delaunay_tolerance", ["liquid.delaunay_tolerance=1e-4"]),
        Variant("delaunay tolerance 1e-8", "liquid.delaunay_tolerance", ["liquid.delaunay_tolerance=1e-8"]),
    ] + dt_variants(2.0, 0.5))

# The morphology study of the funicular model (input/morphology.yaml: condensation on 2000 fixed
# grains): 700 steps reach Wc = 0.071, past the first clusters (step 560, Wc = 0.057). As on the
# trimer, fixed grains leave the solver keys nothing to do; dt sets how much liquid condenses
# between two relaxations of the criteria.
MORPHOLOGY = SceneBench(
    name="morphology", file="input/morphology.yaml", steps=700, dt=1, every=10, snapshot_every=0,
    fixed_grains=True, headline="cluster_share",
    variants=preset_variants([]) + dt_variants(2.0, 0.5, 0.25))

SCENES = {s.name: s for s in (DEPOSITION, SHEAR_CELL, IMBIBITION, TRIMER, FUNICULAR_LID, MORPHOLOGY)}

HEADLINE_NAMES = {"cluster_share": "share of the liquid in clusters (not bridges), last row: |relative error|",
                  "liquid_force": "liquid force on the grains, last row: |relative error|",
                  "floor_force": "floor force (last 10 %): |relative error|",
                  "mu_eff": "lid's mu_eff = F_x / F_z: |relative error|",
                  "front": "front height: largest |error| / R",
                  "v_form": "liquid volume at the trimer's formation: |relative error|"}


def slug(label: str) -> str:
    return "".join(c if c.isalnum() else "_" for c in label).strip("_")


def wetcd(exe: Path, args: list, log: Path, timeout: float) -> float:
    t0 = time.monotonic()
    with log.open("w") as f:
        subprocess.run([str(exe)] + args, check=True, timeout=timeout, stdout=f, stderr=subprocess.STDOUT)
    return time.monotonic() - t0


def make_grains(exe: Path, scene: SceneBench, workdir: Path, timeout: float):
    """For a scene of fixed grains: its generated packing as a grains file (x y z r, round-trip
    decimals), from the snapshot of a 1-step run (fixed grains do not move). None for a scene of
    moving grains: its generator is cheap, deterministic, and runs in every variant."""
    if not scene.fixed_grains:
        return None
    grains = workdir / scene.name / "grains.txt"
    if grains.exists():
        return grains
    out = workdir / scene.name / "packing"
    out.mkdir(parents=True, exist_ok=True)
    wetcd(exe, ["run", str(ROOT / scene.file), "--output", str(out), "--set", "time.steps=1",
                "--set", "output.snapshot_every=1", "--set", "output.checkpoint_every=0"],
          out / "log.txt", timeout)
    with h5py.File(out / "snap_00000001.h5", "r") as h:
        x = np.asarray(h["/particles/position"][...])
        r = np.asarray(h["/particles/radius"][...])
    with grains.open("w") as f:
        f.write(f"# {len(r)} grains of {scene.file}, generated by its packing generator\n")
        for (a, b, c), rr in zip(x.tolist(), r.tolist()):
            f.write(f"{a!r} {b!r} {c!r} {rr!r}\n")
    return grains


def run_variant(exe: Path, scene: SceneBench, variant: Variant, grains: Path, workdir: Path,
                timeout: float) -> Path:
    out = workdir / scene.name / slug(variant.label)
    dt = scene.dt * variant.dt_factor
    steps = int(round(scene.steps / variant.dt_factor))
    every = max(1, int(round(scene.every / variant.dt_factor)))
    snap = int(round(scene.snapshot_every / variant.dt_factor))
    sets = ([f"particles.file={grains}", "particles.generate=null"] if grains else []) + [
            f"time.dt={dt!r}", f"time.steps={steps}", f"output.every={every}",
            f"output.snapshot_every={snap}", "output.checkpoint_every=0"] + variant.sets
    args = ["run", str(ROOT / scene.file), "--output", str(out)]
    for s in sets:
        args += ["--set", s]
    if out.exists():
        subprocess.run(["rm", "-rf", str(out)], check=True)
    out.mkdir(parents=True)
    seconds = wetcd(exe, args, out / "log.txt", timeout)
    (out / "bench_wall_seconds.txt").write_text(f"{seconds!r}\n")
    return out


def profile_summary(out: Path) -> tuple:
    prof = json.loads((out / "profile.json").read_text())
    stages = sorted(prof["stages"].items(), key=lambda kv: -kv[1])
    return stages[:2]


def wall_seconds(out: Path) -> float:
    return float((out / "bench_wall_seconds.txt").read_text())


# --- quantities --------------------------------------------------------------------------------

def deposition_quantities(out: Path) -> dict:
    s = read_series(out)
    t, f = s["time"], s["wall.floor.force"]
    tail = t > 0.9 * t[-1]
    return {"floor_force": float(np.mean(f[tail])), "max_overlap": float(np.max(s["max_overlap"])),
            "mean_sweeps": float(np.mean(s["iterations"][s["step"] > 0])),
            "capped_steps": int(np.sum(s["capped_steps"]))}


def shear_cell_quantities(out: Path) -> dict:
    from wetcd_post.liquid import directory_diffusion
    s = read_series(out)
    snaps = sorted(out.glob("snap_*.h5"))
    fx, fz = [], []
    for p in snaps[len(snaps) // 2:]:
        with h5py.File(p, "r") as h:
            names = [n.decode() if isinstance(n, bytes) else str(n) for n in h["/walls/name"][...]]
            force = np.asarray(h["/walls/force"][...])
        lid = force[names.index("lid")]
        fx.append(abs(lid[0]))
        fz.append(abs(lid[2]))
    fit, _ = directory_diffusion(out, wall="lid", bins=20, zrange=(0.0, 21.0))
    drift = (s["liquid_volume"] - s["liquid_volume"][0]) / s["liquid_volume"][0]
    return {"mu_eff": float(np.mean(fx) / np.mean(fz)), "D": float(fit.diffusion),
            "D_stderr": float(fit.diffusion_stderr), "liquid_drift": float(np.max(np.abs(drift))),
            "mean_sweeps": float(np.mean(s["iterations"][s["step"] > 0])),
            "capped_steps": int(np.sum(s["capped_steps"]))}


def imbibition_quantities(out: Path) -> dict:
    s = read_series(out)
    balance = s["liquid_volume"] - s["liquid_volume"][0] - (s["reservoir_inflow"] - s["reservoir_inflow"][0])
    return {"time": s["time"], "front": s["front_height"], "liquid_volume": float(s["liquid_volume"][-1]),
            "balance": float(np.max(np.abs(balance)) / max(1e-300, float(np.max(np.abs(s["liquid_volume"]))))),
            "pressure_iterations": float(np.sum(s["pressure_iterations"]))}


def errors(scene: SceneBench, q: dict, ref: dict) -> dict:
    """The relative errors (the front: largest difference in units of R) against the reference."""
    if scene.name == "deposition":
        return {"floor_force": (q["floor_force"] - ref["floor_force"]) / ref["floor_force"]}
    if scene.name == "shear_cell":
        return {"mu_eff": (q["mu_eff"] - ref["mu_eff"]) / ref["mu_eff"], "D": (q["D"] - ref["D"]) / ref["D"]}
    if scene.name == "trimer":
        return {"v_form": (q["v_form"] - ref["v_form"]) / ref["v_form"], "p_max": (q["p_max"] - ref["p_max"]) / ref["p_max"]}
    if scene.name == "morphology":
        return {"cluster_share": (q["cluster_share"] - ref["cluster_share"]) / ref["cluster_share"],
                "first_cluster_content": (q["first_cluster_content"] - ref["first_cluster_content"])
                / ref["first_cluster_content"]}
    if scene.name == "funicular_lid":
        lid_ref = np.interp(q["time"], ref["time"], ref["lid"])
        return {"liquid_force": (q["liquid_force"] - ref["liquid_force"]) / ref["liquid_force"],
                "lid": float(np.max(np.abs(q["lid"] - lid_ref))) / scene.radius}
    front_ref = np.interp(q["time"], ref["time"], ref["front"])
    return {"front": float(np.max(np.abs(q["front"] - front_ref))) / scene.radius,
            "liquid_volume": (q["liquid_volume"] - ref["liquid_volume"]) / ref["liquid_volume"]}


def trimer_quantities(out: Path) -> dict:
    s = read_series(out)
    on = np.nonzero(s["n_trimers"] >= 1)[0]
    if on.size == 0:
        raise ValueError(f"{out}: no trimer formed")
    form = int(on[0])
    # The volume of the row where the trimer first stands, per 3 R^3 (R = 1), as Fig. 13, and
    # the bridges' pressure in the row before.
    return {"v_form": float(s["liquid_volume"][form] / 3.0),
            "p_max": float(s["largest_body_pressure"][form - 1]), "t_form": float(s["time"][form])}


def funicular_lid_quantities(out: Path) -> dict:
    s = read_series(out)
    drift = (s["liquid_volume"] - s["liquid_volume"][0]) / s["liquid_volume"][0]
    return {"time": s["time"], "lid": s["wall.lid.position"], "liquid_force": float(s["liquid_force"][-1]),
            "lid_final": float(s["wall.lid.position"][-1]), "rebuilds": int(np.sum(s["network_rebuilds"])),
            "n_bridges": float(s["n_bridges"][-1]), "n_trimers": float(s["n_trimers"][-1]),
            "liquid_drift": float(np.max(np.abs(drift))),
            "mean_sweeps": float(np.mean(s["iterations"][s["step"] > 0])),
            "capped_steps": int(np.sum(s["capped_steps"]))}


def morphology_quantities(out: Path) -> dict:
    s = read_series(out)
    on = np.nonzero(s["clusters"] > 0)[0]
    volume = s["liquid_volume"][-1]
    return {"cluster_share": float(1.0 - s["v_bridges"][-1] / volume), "content": float(s["liquid_content"][-1]),
            "clusters": float(s["clusters"][-1]),
            "first_cluster_content": float(s["liquid_content"][on[0]]) if on.size else float("nan")}


QUANTITIES = {"morphology": morphology_quantities, "funicular_lid": funicular_lid_quantities, "deposition": deposition_quantities, "shear_cell": shear_cell_quantities,
              "imbibition_front": imbibition_quantities, "trimer": trimer_quantities}


def pareto(points: list) -> list:
    """Indices of the points (cost, error) no other point beats in both."""
    keep = []
    for i, (c, e) in enumerate(points):
        if not any((c2 <= c and e2 <= e) and (c2 < c or e2 < e) for j, (c2, e2) in enumerate(points) if j != i):
            keep.append(i)
    return sorted(keep, key=lambda i: points[i][0])


def plot(rows: list, png: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    scenes = [s for s in SCENES if any(r["scene"] == s for r in rows)]
    cols = min(3, len(scenes))
    rows_ = (len(scenes) + cols - 1) // cols
    fig, axes = plt.subplots(rows_, cols, figsize=(5.6 * cols, 4.6 * rows_), squeeze=False)
    for ax in axes.flat[len(scenes):]:
        ax.set_visible(False)
    for ax, name in zip(axes.flat, scenes):
        mine = [r for r in rows if r["scene"] == name and r["variant"] != "reference"]
        nonzero = [r["error"] for r in mine if r["error"] > 0]
        floor = 0.3 * min(nonzero) if nonzero else 1e-3  # an error of exactly 0 is drawn here
        pts = [(r["wall_seconds"], r["error"] if r["error"] > 0 else floor) for r in mine]
        for r, (c, e) in zip(mine, pts):
            marker = "s" if r["knob"] == "preset" else "o"
            ax.plot(c, e, marker, color="C3" if r["knob"] == "preset" else "C0")
            text = r["variant"] + (" (= reference, error 0)" if r["error"] == 0 else "")
            ax.annotate(text, (c, e), fontsize=7, xytext=(3, 3), textcoords="offset points")
        front = pareto(pts)
        ax.plot([pts[i][0] for i in front], [pts[i][1] for i in front], "-", color="0.5", lw=1, zorder=0)
        ref = next(r for r in rows if r["scene"] == name and r["variant"] == "reference")
        ax.axvline(ref["wall_seconds"], color="0.7", ls="--", lw=1)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("wall time of the run [s] (dashed: reference)", fontsize=9)
        ax.set_ylabel(mine[0]["error_name"], fontsize=9)
        ax.set_title(f"{name}: error against cost (squares: presets)", fontsize=10)
    fig.tight_layout()
    fig.savefig(png, dpi=120)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", nargs="+", default=list(SCENES), choices=list(SCENES))
    ap.add_argument("--jobs", type=int, default=2, help="runs at a time (default 2)")
    ap.add_argument("--scale", type=float, default=1.0, help="multiplies every scene's steps")
    ap.add_argument("--workdir", type=Path, default=Path("/tmp/wetcd_knobs"))
    ap.add_argument("--timeout", type=float, default=7200)
    ap.add_argument("--exe", type=Path, default=ROOT / "build" / "wetcd")
    ap.add_argument("--analyse-only", action="store_true", help="use the runs already in --workdir")
    args = ap.parse_args()

    benches = []
    for name in args.scenes:
        s = SCENES[name]
        s.steps = max(1, int(round(s.steps * args.scale)))
        s.every = max(1, int(round(s.every * min(1.0, args.scale))))
        s.snapshot_every = int(round(s.snapshot_every * min(1.0, args.scale)))
        benches.append(s)

    if not args.analyse_only:
        grains = {}
        for s in benches:
            grains[s.name] = make_grains(args.exe, s, args.workdir, args.timeout)
        jobs = [(s, v) for s in benches for v in s.variants]
        # The longest first (the references), so that two at a time finish together.
        jobs.sort(key=lambda sv: 0 if sv[1].label == "reference" else 1)
        with futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
            pending = {pool.submit(run_variant, args.exe, s, v, grains[s.name], args.workdir, args.timeout):
                       (s, v) for s, v in jobs}
            for done in futures.as_completed(pending):
                s, v = pending[done]
                done.result()
                print(f"{s.name}: {v.label}: {wall_seconds(args.workdir / s.name / slug(v.label)):.1f} s", flush=True)

    rows = []
    for s in benches:
        outs = {v.label: args.workdir / s.name / slug(v.label) for v in s.variants}
        q = {label: QUANTITIES[s.name](out) for label, out in outs.items()}
        ref = q["reference"]
        ref_seconds = wall_seconds(outs["reference"])
        for v in s.variants:
            e = errors(s, q[v.label], ref)
            stages = profile_summary(outs[v.label])
            secs = wall_seconds(outs[v.label])
            row = {"scene": s.name, "variant": v.label, "knob": v.knob, "wall_seconds": secs,
                   "cost_vs_reference": secs / ref_seconds,
                   "stage_1": f"{stages[0][0]} {stages[0][1]:.1f} s",
                   "stage_2": f"{stages[1][0]} {stages[1][1]:.1f} s" if len(stages) > 1 else ""}
            for k, val in e.items():
                row[f"error_{k}"] = val
            # The error plotted: the scene's headline quantity (D of the shear cell is in the table,
            # but over the run's strain its scatter between runs exceeds the knobs' effect).
            row["error"] = abs(e[s.headline])
            row["error_name"] = HEADLINE_NAMES[s.headline]
            for k, val in q[v.label].items():
                if not isinstance(val, np.ndarray):
                    row[k] = val
            rows.append(row)

    results = ROOT / "bench" / "results"
    results.mkdir(parents=True, exist_ok=True)
    fields = []
    for r in rows:
        fields += [k for k in r if k not in fields]
    with (results / "knobs.csv").open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields)
        w.writeheader()
        w.writerows(rows)
    plot(rows, results / "knobs.png")

    for s in benches:
        mine = [r for r in rows if r["scene"] == s.name]
        errs = [k for k in mine[0] if k.startswith("error_") and k != "error_name"]
        print(f"\n{s.name} ({s.steps} steps at dt {s.dt:g})\n")
        print("| variant | knob | wall s | cost / reference | top stages | " + " | ".join(errs) + " | extra |")
        print("|---|---|---:|---:|---|" + "---:|" * len(errs) + "---|")
        for r in mine:
            extra = []
            for k in ("mean_sweeps", "capped_steps", "max_overlap", "mu_eff", "D", "D_stderr", "liquid_drift",
                      "liquid_volume", "balance", "pressure_iterations", "v_form", "p_max", "t_form",
                      "rebuilds", "n_bridges", "n_trimers", "lid_final", "liquid_force", "cluster_share",
                      "content", "clusters", "first_cluster_content"):
                if k in r:
                    extra.append(f"{k} {r[k]:.4g}")
            print(f"| {r['variant']} | {r['knob']} | {r['wall_seconds']:.1f} | {r['cost_vs_reference']:.3f} | "
                  f"{r['stage_1']}; {r['stage_2']} | " + " | ".join(f"{r[k]:+.2e}" for k in errs) +
                  " | " + ", ".join(extra) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
