"""Funicular model studies (chapter Sec. 4.2): trimer formation and decay (Fig. 13), morphology
statistics (Figs. 14-15), Haines jumps (Fig. 16) and the liquid balance of moving grains, read
from the series of funicular runs.

    from wetcd_post.funicular import trimer_events, plot_trimer, morphology_shares, haines_jumps, liquid_balance
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Union

import h5py
import numpy as np

from .plots import title_scenes
from .series import read_series

PathLike = Union[str, os.PathLike]

#: Morphology classes in the order of the series columns n_* / v_*.
MORPHOLOGIES = ("bridges", "trimers", "pentamers", "heptamers", "tetrahedral", "large")


def opening_angle(directory: PathLike) -> float:
    """alpha_23 in degrees: half the angle at grain 1 between the directions to grains 2 and 3
    (ids 0, 1, 2 of the run's first snapshot or checkpoint)."""
    files = sorted(Path(directory).glob("snap_*.h5")) + sorted(Path(directory).glob("checkpoint_*.h5"))
    if not files:
        raise FileNotFoundError(f"no snap_*.h5 or checkpoint_*.h5 in {directory}")
    with h5py.File(files[0], "r") as f:
        ids = np.asarray(f["/particles/id"])
        x = np.asarray(f["/particles/position"])[np.argsort(ids)]
    a, b = x[1] - x[0], x[2] - x[0]
    return 0.5 * math.degrees(math.atan2(np.linalg.norm(np.cross(a, b)), float(np.dot(a, b))))


@dataclass
class TrimerEvents:
    """What one condensation-evaporation run of input/trimer.yaml did (pressures P R / gamma,
    volumes V / (3 R^3))."""
    alpha: float
    p_max: float            # bridges' pressure in the row before the trimer formed
    v_form: float
    p_min: float            # trimer's pressure in the row before it decayed
    v_decay: float
    bridges_after: int      # free bridges left by the decay
    d3_during: bool         # a bridge ruptured while the trimer stood (its formation row included)
    decay_type: int         # 1: into two bridges; 2: slow transition into two; 3: into three

    @property
    def regime(self) -> str:
        return "d1" if self.decay_type == 3 else "d3"


def trimer_events(directory: PathLike, radius: float = 1.0, surface_tension: float = 1.0) -> TrimerEvents:
    """The formation and decay of the trimer in a run (condensation then evaporation)."""
    s = read_series(directory)
    n_tri, n_br = s["n_trimers"], s["n_bridges"]
    p = s["largest_body_pressure"] * radius / surface_tension
    v = s["liquid_volume"] / (3 * radius ** 3)
    on = np.nonzero(n_tri >= 1)[0]
    if on.size == 0:
        raise ValueError(f"{directory}: no trimer formed (series column n_trimers is 0 throughout)")
    form = int(on[0])
    off = [k for k in range(form + 1, len(n_tri)) if n_tri[k] == 0 and n_tri[k - 1] >= 1]
    if not off:
        raise ValueError(f"{directory}: the trimer did not decay (evaporate it: see jobs/trimer_sweep.sbatch)")
    decay = off[0]
    d3 = bool(np.any(s["fired_d3"][form:decay] > 0))
    after = int(n_br[decay])
    kind = 3 if after >= 3 else (2 if d3 else 1)
    return TrimerEvents(alpha=opening_angle(directory), p_max=float(p[form - 1]), v_form=float(v[form]),
                        p_min=float(p[decay - 1]), v_decay=float(v[decay]), bridges_after=after, d3_during=d3,
                        decay_type=kind)


def regime_boundary(events: Sequence[TrimerEvents]) -> Optional[float]:
    """Mid-way between the largest angle whose trimer drains by d1 into three bridges and the
    smallest angle where a bridge rupture (d3) ends it; None if one regime is missing."""
    d1 = [e.alpha for e in events if e.regime == "d1"]
    d3 = [e.alpha for e in events if e.regime == "d3"]
    if not d1 or not d3:
        return None
    return 0.5 * (max(d1) + min(a for a in d3 if a > max(d1))) if any(a > max(d1) for a in d3) else None


def plot_trimer(directories: Sequence[PathLike], png: Optional[PathLike] = None) -> Path:
    """Fig. 13: (a) P R / gamma against V / (3 R^3) of the run with the smallest angle, trimer
    and bridge branches with P_max and P_min marked; (b) P_min against alpha_23 by decay type."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    dirs = sorted((Path(d) for d in directories), key=opening_angle)
    events = [trimer_events(d) for d in dirs]
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2))
    s = read_series(dirs[0])
    v = s["liquid_volume"] / 3
    p = s["largest_body_pressure"]
    tri, br = s["n_trimers"] >= 1, (s["n_bridges"] == 3) & (s["n_trimers"] == 0)
    a.plot(v[br], p[br], ".", ms=2, label="three bridges")
    a.plot(v[tri], p[tri], ".", ms=2, label="trimer")
    e = events[0]
    a.axhline(e.p_max, ls="--", lw=0.8, color="k")
    a.axhline(e.p_min, ls=":", lw=0.8, color="k")
    a.annotate(f"P_max = {e.p_max:.2f}", (e.v_form, e.p_max), textcoords="offset points", xytext=(5, 5))
    a.annotate(f"P_min = {e.p_min:.2f}", (e.v_decay, e.p_min), textcoords="offset points", xytext=(5, -12))
    a.set_xlabel("liquid volume V / (3 R^3) [-]")
    a.set_ylabel("pressure P R / gamma [-]")
    a.set_title(f"trimer formation and decay, alpha_23 = {e.alpha:.1f} deg")
    a.legend()
    names = {1: "two bridges", 2: "slow transition into two", 3: "three bridges"}
    for kind, marker in ((3, "o"), (1, "s"), (2, "^")):
        pts = [(x.alpha, x.p_min) for x in events if x.decay_type == kind]
        if pts:
            b.plot(*zip(*pts), marker, label=f"({kind}) {names[kind]}")
    boundary = regime_boundary(events)
    if boundary is not None:
        b.axvline(boundary, ls="--", color="k", lw=0.8)
        b.annotate(f"d1 | d3 at {boundary:.2f} deg", (boundary, min(x.p_min for x in events)),
                   textcoords="offset points", xytext=(4, 4))
    b.set_xlabel("opening angle alpha_23 [deg]")
    b.set_ylabel("decay pressure P_min R / gamma [-]")
    b.set_title("trimer decay against the opening angle")
    b.legend()
    out = Path(png) if png else dirs[0] / "trimer.png"
    title_scenes(fig, dirs, f"trimer formation and decay, {len(dirs)} run{'s' if len(dirs) > 1 else ''}")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out


def morphology_shares(directory: PathLike, bridge_content: float = 0.02) -> Dict[str, np.ndarray]:
    """Figs. 15a-b: per morphology the count over N_bridge (the number of bridges at the row whose
    liquid content is nearest to `bridge_content`) and the share of the liquid, against Wc."""
    s = read_series(directory)
    wc = s["liquid_content"]
    k = int(np.argmin(np.abs(wc - bridge_content)))
    n_bridge = s["n_bridges"][k]
    if not n_bridge > 0:
        raise ValueError(f"{directory}: no bridges at Wc = {wc[k]:.3g}")
    structures = sum(s["v_" + m] for m in MORPHOLOGIES)
    out = {"wc": wc, "n_bridge": np.full_like(wc, n_bridge)}
    for m in MORPHOLOGIES:
        out["n_" + m] = s["n_" + m] / n_bridge
        out["share_" + m] = np.divide(s["v_" + m], structures, out=np.zeros_like(wc), where=structures > 0)
    return out


def plot_morphology(directory: PathLike, png: Optional[PathLike] = None, bridge_content: float = 0.02) -> Path:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    m = morphology_shares(directory, bridge_content)
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2))
    for name in MORPHOLOGIES:
        a.plot(m["wc"], m["n_" + name], label=name)
        b.plot(m["wc"], m["share_" + name], label=name)
    a.set_yscale("symlog", linthresh=1e-3)
    a.set_xlabel("liquid content Wc [-]")
    a.set_ylabel(f"N / N_bridge, N_bridge = {int(m['n_bridge'][0])} at Wc ~ {bridge_content} [-]")
    a.set_title("morphologies against liquid content")
    b.set_xlabel("liquid content Wc [-]")
    b.set_ylabel("V_struct / V_liquid [-]")
    b.set_title("share of the liquid in each morphology")
    a.legend(), b.legend()
    out = Path(png) if png else Path(directory) / "morphology.png"
    title_scenes(fig, [directory], "liquid morphologies under condensation (Figs. 15 a, b)")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out


@dataclass
class HainesJump:
    step: int
    volume: float  # the injected body's volume after the jump (the largest cluster once there is one)
    drop: float    # pressure drop (P before - P after, > 0)


def _body_volume(s) -> np.ndarray:
    """The injected body's volume: the largest cluster once one exists (the injected one grows
    fastest), before that the injected liquid plus the bridge's share of the initial liquid."""
    v = np.where(s["largest_cluster_volume"] > 0, s["largest_cluster_volume"], np.nan)
    return v


def haines_jumps(directory: PathLike, min_drop: float = 0.0) -> List[HainesJump]:
    """The pressure drops of the injected body (column pressure_source_body) while it grows:
    rows where the pressure falls by more than `min_drop` although liquid was added."""
    s = read_series(directory)
    p, src = s["pressure_source_body"], s["source_volume"]
    body = _body_volume(s)
    out = []
    for k in range(1, len(p)):
        if np.isfinite(p[k]) and np.isfinite(p[k - 1]) and p[k] < p[k - 1] - min_drop and src[k] > src[k - 1]:
            out.append(HainesJump(int(s["step"][k]), float(body[k]), float(p[k - 1] - p[k])))
    return out


def plot_haines(directory: PathLike, png: Optional[PathLike] = None) -> Path:
    """Fig. 16: (a) the injected body's pressure against the injected volume up to the first
    cluster and a little after; (b) against the cluster's volume, the Haines jumps visible."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    s = read_series(directory)
    p, src, body = s["pressure_source_body"], s["source_volume"], _body_volume(s)
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2))
    first = int(np.argmax(np.isfinite(body))) if np.any(np.isfinite(body)) else len(p)
    upto = min(len(p), max(first * 3, 10))
    a.plot(src[:upto], p[:upto], ".-", lw=0.8, ms=3)
    if first < len(p):
        a.axvline(src[first], ls="--", lw=0.8, color="k")
        a.annotate("first cluster", (src[first], p[first]), textcoords="offset points", xytext=(5, -12))
    a.set_xlabel("injected volume [length³]")
    a.set_ylabel("P of the injected body [force/length²]")
    a.set_title("a bridge grows, a cluster forms")
    ok = np.isfinite(body) & np.isfinite(p)
    b.plot(body[ok], p[ok], lw=0.8)
    b.set_xlabel("volume of the cluster [length³]")
    b.set_ylabel("P of the injected body [force/length²]")
    b.set_title("Haines jumps under constant-flux injection")
    out = Path(png) if png else Path(directory) / "haines.png"
    title_scenes(fig, [directory], "injection at constant flux (Fig. 16)")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out


def liquid_balance(directory: PathLike) -> Dict[str, np.ndarray]:
    """The liquid bookkeeping of a funicular run: per row the relative error of the balance
    (liquid - initial - source) / initial, the rebuilds so far, the clusters and filled pores."""
    s = read_series(directory)
    v0 = s["liquid_volume"][0]
    return {"step": s["step"], "error": (s["liquid_volume"] - v0 - (s["source_volume"] - s["source_volume"][0])) / v0,
            "rebuilds": np.cumsum(s["network_rebuilds"]), "clusters": s["clusters"], "filled_pores": s["filled_pores"],
            "n_trimers": s["n_trimers"], "n_large": s["n_large"]}


def plot_liquid_balance(directories: Sequence[PathLike], png: Optional[PathLike] = None) -> Path:
    """Moving grains (docs/FUNICULAR.md): (a) the liquid balance's relative error against the step,
    (b) network rebuilds so far, (c) clusters and filled pores, one line per run (e.g. 1 and 2 ranks)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a, b, c) = plt.subplots(1, 3, figsize=(14, 4.2))
    for d in directories:
        r = liquid_balance(d)
        label = Path(d).name
        a.plot(r["step"], np.abs(r["error"]) + 1e-18, lw=0.8, label=label)
        b.plot(r["step"], r["rebuilds"], lw=0.8, label=label)
        c.plot(r["step"], r["clusters"], lw=0.8, label=f"{label}: clusters")
        c.plot(r["step"], r["filled_pores"], lw=0.8, ls="--", label=f"{label}: filled pores")
    a.set_yscale("log")
    a.set_xlabel("step [-]")
    a.set_ylabel("|liquid - initial - source| / initial [-]")
    a.set_title("liquid balance (1e-18 added for the log scale)")
    b.set_xlabel("step [-]")
    b.set_ylabel("network rebuilds so far [-]")
    b.set_title("pore network triangulated anew")
    c.set_xlabel("step [-]")
    c.set_ylabel("count [-]")
    c.set_title("liquid clusters carried over")
    for ax in (a, b, c):
        ax.legend(fontsize=7)
    out = Path(png) if png else Path(directories[0]) / "liquid_balance.png"
    title_scenes(fig, directories, "liquid balance with moving grains")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out


def add_commands(sub) -> None:
    """Register 'trimer', 'morphology', 'haines' and 'liquid-balance' on an argparse sub-parser set."""
    s = sub.add_parser("trimer", help="Fig. 13 from trimer runs (one directory per opening angle, PNG)")
    s.add_argument("dirs", nargs="+", help="output directories of jobs/trimer_sweep.sbatch")
    s.add_argument("--png", help="output image (default: the first directory's trimer.png)")
    s = sub.add_parser("morphology", help="Figs. 15a-b: morphology counts and liquid shares against Wc (PNG)")
    s.add_argument("dir", help="output directory of a funicular condensation run")
    s.add_argument("--png", help="output image (default DIR/morphology.png)")
    s.add_argument("--bridge-content", type=float, default=0.02, help="Wc at which N_bridge is taken (default 0.02)")
    s = sub.add_parser("haines", help="Fig. 16: pressure of the injected body against its volume (PNG), jumps listed")
    s.add_argument("dir", help="output directory of a funicular injection run")
    s.add_argument("--png", help="output image (default DIR/haines.png)")
    s = sub.add_parser("liquid-balance", help="moving grains: liquid balance, rebuilds and clusters against the step (PNG)")
    s.add_argument("dirs", nargs="+", help="output directories of funicular runs (e.g. 1 and 2 ranks)")
    s.add_argument("--png", help="output image (default: the first directory's liquid_balance.png)")


def run_command(args) -> int:
    if args.command == "liquid-balance":
        for d in args.dirs:
            r = liquid_balance(d)
            print(f"{d}: largest |balance error| {np.max(np.abs(r['error'])):.3e} over {len(r['step'])} rows, "
                  f"{int(r['rebuilds'][-1])} rebuilds, {int(r['clusters'][-1])} clusters at the end")
        print(plot_liquid_balance(args.dirs, args.png))
        return 0
    if args.command == "trimer":
        events = sorted((trimer_events(d) for d in args.dirs), key=lambda e: e.alpha)
        print("alpha_23  P_max  P_min  V_form/3R^3  V_decay/3R^3  bridges_after  type  regime")
        for e in events:
            print(f"{e.alpha:8.3f} {e.p_max:6.3f} {e.p_min:6.3f} {e.v_form:11.5f} {e.v_decay:13.5f} "
                  f"{e.bridges_after:14d} {e.decay_type:5d}  {e.regime}")
        b = regime_boundary(events)
        print("regime boundary (d1 | d3):", "none in these runs" if b is None else f"{b:.3f} deg")
        print(plot_trimer(args.dirs, args.png))
        return 0
    if args.command == "morphology":
        print(plot_morphology(args.dir, args.png, args.bridge_content))
        return 0
    jumps = haines_jumps(args.dir)
    print("step  volume  pressure drop")
    for j in jumps:
        print(f"{j.step} {j.volume:.6g} {j.drop:.6g}")
    print(plot_haines(args.dir, args.png))
    return 0
