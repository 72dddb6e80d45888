"""Pore network of the pressure-driven imbibition model: saturation, front and Fig. 17 views.

A snapshot of a pore-network run holds the tetrahedral pore cells in /pores (see
:func:`load_pores`). A cell is empty (0), filling (1), saturated (2) or a reservoir/entry cell
(3) kept at the entry pressure. The liquid body of the chapter's Fig. 17 is the set of cells in
states 1-3, coloured by the reduced pressure P R / gamma.

    from wetcd_post.pores import load_pores, saturation_profile, front_history, plot_imbibition
"""
from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import List, NamedTuple, Optional, Sequence, Tuple, Union

import h5py
import numpy as np

from .liquid import bin_index, height_bin_edges, pick_evenly
from .plots import title_scenes
from .series import read_series, series_path
from .snapshot import _decode, list_snapshots

PathLike = Union[str, os.PathLike]

#: cell_state values written by the pore model.
EMPTY, FILLING, SATURATED, RESERVOIR = 0, 1, 2, 3

#: series.csv columns read by :func:`front_history`.
FRONT_COLUMNS = ("time", "front_height", "saturated_pores", "liquid_volume", "reservoir_inflow")

#: Snapshots rendered like Fig. 17 by :func:`plot_imbibition`.
RENDERED_SNAPSHOTS = 4


@dataclass
class Pores:
    """The /pores group of one snapshot plus the grain radii/positions (for R)."""
    path: Path
    step: int
    time: float
    vertex_position: np.ndarray      # (V,3)
    vertex_grain: np.ndarray         # (V,) uint64 grain id of each vertex
    cell_vertex: np.ndarray          # (C,4) indices into the vertices
    cell_volume: np.ndarray          # (C,) free pore volume
    cell_state: np.ndarray           # (C,) 0 empty, 1 filling, 2 saturated, 3 reservoir
    cell_saturation: np.ndarray      # (C,)
    cell_content: np.ndarray         # (C,) liquid volume
    cell_pressure: np.ndarray        # (C,)
    cell_centre: np.ndarray          # (C,3)
    face_cells: np.ndarray           # (F,2) int32, -1 outside
    face_area: np.ndarray            # (F,)
    face_r_eff: np.ndarray           # (F,)
    face_conductance: np.ndarray     # (F,)
    face_meniscus_radius: np.ndarray  # (F,)
    reservoir_inflow: float          # cumulative volume taken from the reservoir
    particle_radius: np.ndarray      # (N,)
    particle_position: np.ndarray    # (N,3)

    def __len__(self) -> int:
        return int(self.cell_state.shape[0])

    @property
    def liquid(self) -> np.ndarray:
        """(C,) bool: the cells of the liquid body (filling, saturated, reservoir)."""
        return np.isin(self.cell_state, (FILLING, SATURATED, RESERVOIR))


_CELL_FIELDS = {"cell_vertex": (4,), "cell_volume": (), "cell_state": (),
                "cell_saturation": (), "cell_content": (), "cell_pressure": (),
                "cell_centre": (3,)}
_FACE_FIELDS = {"face_cells": (2,), "face_area": (), "face_r_eff": (), "face_conductance": (),
                "face_meniscus_radius": ()}


def _read(group, name: str, tail, where: str) -> np.ndarray:
    if name not in group:
        raise KeyError(f"{where}/{name}: dataset missing")
    arr = np.asarray(group[name][()])
    if arr.ndim == 0:
        arr = arr.reshape(1)
    if tail and arr.size == 0:
        arr = arr.reshape((0,) + tuple(tail))
    if arr.shape[1:] != tuple(tail):
        raise ValueError(f"{where}/{name}: expected shape (n{''.join(f',{t}' for t in tail)}),"
                         f" got {arr.shape}")
    return arr


def load_pores(snapshot_path: PathLike) -> Pores:
    """Read /pores (and /particles radius, position) of one snapshot, checking that the cell
    and face arrays agree in length, so later binning cannot silently misalign them."""
    path = Path(snapshot_path)
    if not path.is_file():
        raise FileNotFoundError(f"snapshot file not found: {path}")
    with h5py.File(path, "r") as f:
        attrs = {k: _decode(v) for k, v in f.attrs.items()}
        if "time" not in attrs:
            raise KeyError(f"{path}: root attribute 'time' missing")
        g = f.get("pores")
        if g is None:
            raise KeyError(f"{path}: group /pores missing, no pore network in this snapshot "
                           f"(not a pore-model run?)")
        w = f"{path}:/pores"
        data = {"vertex_position": _read(g, "vertex_position", (3,), w),
                "vertex_grain": _read(g, "vertex_grain", (), w)}
        for fields in (_CELL_FIELDS, _FACE_FIELDS):
            for name, tail in fields.items():
                data[name] = _read(g, name, tail, w)
        inflow = _read(g, "reservoir_inflow", (), w)
        if inflow.shape != (1,):
            raise ValueError(f"{w}/reservoir_inflow: expected one value, got {inflow.shape}")
        p = f.get("particles")
        radius = (np.asarray(p["radius"][()], dtype=np.float64).reshape(-1)
                  if p is not None and "radius" in p else np.zeros(0))
        position = (_read(p, "position", (3,), f"{path}:/particles")
                    if p is not None and "position" in p else np.zeros((0, 3)))
    for fields in (_CELL_FIELDS, _FACE_FIELDS):
        names = list(fields)
        n = data[names[0]].shape[0]
        for name in names[1:]:
            if data[name].shape[0] != n:
                raise ValueError(f"{w}/{name}: {data[name].shape[0]} rows, "
                                 f"{names[0]} has {n}")
    nv = data["vertex_position"].shape[0]
    if data["vertex_grain"].shape[0] != nv:
        raise ValueError(f"{w}/vertex_grain: {data['vertex_grain'].shape[0]} rows, "
                         f"vertex_position has {nv}")
    if data["cell_vertex"].size and int(np.max(data["cell_vertex"])) >= nv:
        raise ValueError(f"{w}/cell_vertex: index {int(np.max(data['cell_vertex']))} "
                         f"out of range, {nv} vertices")
    for name in ("vertex_position", "cell_volume", "cell_saturation", "cell_content",
                 "cell_pressure", "cell_centre", "face_area", "face_r_eff", "face_conductance",
                 "face_meniscus_radius"):
        data[name] = data[name].astype(np.float64, copy=False)
    data["cell_state"] = data["cell_state"].astype(np.int64, copy=False)
    data["cell_vertex"] = data["cell_vertex"].astype(np.int64, copy=False)
    data["face_cells"] = data["face_cells"].astype(np.int64, copy=False)
    return Pores(path=path, step=int(attrs.get("step", 0)), time=float(attrs["time"]),
                 reservoir_inflow=float(inflow[0]), particle_radius=radius,
                 particle_position=position, **data)


def _as_pores(pores) -> Pores:
    return pores if isinstance(pores, Pores) else load_pores(pores)


def centre_extent(pores: Pores) -> Tuple[float, float]:
    """(min, max) of the cell-centre heights; (inf, -inf) without cells."""
    z = pores.cell_centre[:, 2]
    return (float(np.min(z)), float(np.max(z))) if z.size else (np.inf, -np.inf)


def _profile_edges(zmin: float, zmax: float, bins: int) -> np.ndarray:
    if not (np.isfinite(zmin) and np.isfinite(zmax)):
        raise ValueError("no pore cells to bin")
    if zmax == zmin:  # one layer of centres: give it a unit-wide bin range
        zmin, zmax = zmin - 0.5, zmax + 0.5
    return height_bin_edges(zmin, zmax, bins)


def saturation_profile(pores, bins: int = 20, zrange: Optional[Tuple[float, float]] = None,
                       include_reservoir: bool = False) -> Tuple[np.ndarray, np.ndarray]:
    """(z bin centres, saturation) over the cell-centre height.

    Saturation of a bin = liquid of its filling/saturated cells over the free volume of its
    cells. Reservoir cells are part of the sample only with ``include_reservoir`` (then counted
    full, liquid = volume); otherwise they are left out of both sums so that the entry layer
    does not read as dry. Liquid of empty cells is not counted. Bins without cells (or with
    zero volume) are NaN. Default range: the cell-centre extent (last bin closed).
    """
    pores = _as_pores(pores)
    if zrange is None:
        zrange = centre_extent(pores)
    edges = _profile_edges(float(zrange[0]), float(zrange[1]), bins)
    nbins = edges.size - 1
    state = pores.cell_state
    counted = np.isin(state, (EMPTY, FILLING, SATURATED))
    if include_reservoir:
        counted |= state == RESERVOIR
    liquid = np.where(np.isin(state, (FILLING, SATURATED)), pores.cell_content, 0.0)
    liquid = np.where(state == RESERVOIR, pores.cell_volume, liquid)
    k = bin_index(pores.cell_centre[:, 2], edges)
    use = counted & (k >= 0)
    vol = np.bincount(k[use], weights=pores.cell_volume[use], minlength=nbins)
    liq = np.bincount(k[use], weights=liquid[use], minlength=nbins)
    with np.errstate(invalid="ignore", divide="ignore"):
        sat = np.where(vol > 0, liq / np.where(vol > 0, vol, 1.0), np.nan)
    return 0.5 * (edges[:-1] + edges[1:]), sat


def mean_radius(pores: Pores) -> float:
    """Mean grain radius R of the snapshot: the length of the reduced pressure P R / gamma."""
    if pores.particle_radius.size == 0:
        raise ValueError(f"{pores.path}: no /particles/radius, give the radius R explicitly")
    return float(np.mean(pores.particle_radius))


def reduced_pressure(pores, surface_tension: float = 1.0,
                     radius: Optional[float] = None) -> np.ndarray:
    """(C,) P R / gamma of every cell (the chapter's dimensionless pressure)."""
    pores = _as_pores(pores)
    if not surface_tension > 0:
        raise ValueError(f"surface tension must be > 0, got {surface_tension}")
    r = mean_radius(pores) if radius is None else float(radius)
    return pores.cell_pressure * r / float(surface_tension)


class FrontHistory(NamedTuple):
    """series.csv columns of the imbibition front, one value per output row."""
    time: np.ndarray
    front_height: np.ndarray
    saturated_pores: np.ndarray
    liquid_volume: np.ndarray
    reservoir_inflow: np.ndarray


def front_history(directory: PathLike) -> FrontHistory:
    """Front height, saturated pores, liquid volume and reservoir inflow against time, read
    from DIR/series.csv (liquid volume and inflow must agree: the reservoir is the only
    source of liquid)."""
    data = read_series(directory)
    missing = [c for c in FRONT_COLUMNS if c not in data]
    if missing:
        raise KeyError(f"{series_path(directory)}: column(s) {missing} missing "
                       f"(not a pore-model run?)")
    return FrontHistory(*(data[c] for c in FRONT_COLUMNS))


def _time_colours(times: Sequence[float], cmap):
    t = np.asarray(times, dtype=np.float64)
    span = float(np.ptp(t)) if t.size else 0.0
    lo = float(t.min()) if t.size else 0.0
    hi = lo + span if span > 0 else lo + 1.0
    return lo, hi, [cmap((ti - lo) / (hi - lo)) for ti in t]


def plot_imbibition(directory: PathLike, png: Optional[PathLike] = None,
                    surface_tension: float = 1.0, radius: Optional[float] = None,
                    bins: int = 20) -> Path:
    """The imbibition run of DIR in one figure; returns the PNG path (default
    DIR/imbibition.png).

    (a) front height and saturated pores, (b) liquid volume and reservoir inflow against
    time, (c) saturation profiles of every snapshot on common bins, (d-g) the liquid body of
    up to 4 snapshots spread over the run, like the chapter's Fig. 17: cell centres sized by
    volume and coloured by P R / gamma on one shared scale (R = mean grain radius unless
    ``radius`` is given).
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import Normalize
    from matplotlib.cm import ScalarMappable
    from mpl_toolkits.mplot3d import Axes3D  # noqa: F401  (registers the 3d projection)

    d = Path(directory)
    if not d.is_dir():
        raise FileNotFoundError(f"output directory not found: {d}")
    series_path(d)
    paths = list_snapshots(d)
    if not paths:
        raise FileNotFoundError(f"no snap_NNNNNNNN.h5 in {d}")
    hist = front_history(d)
    snaps: List[Pores] = [load_pores(p) for p in paths]
    shown = pick_evenly(snaps, RENDERED_SNAPSHOTS)
    png = Path(png) if png is not None else d / "imbibition.png"

    fig = plt.figure(figsize=(17.0, 10.0))
    outer = fig.add_gridspec(2, 1, height_ratios=(1.0, 1.15), hspace=0.25)
    top = outer[0].subgridspec(1, 3, wspace=0.45)
    bottom = outer[1].subgridspec(1, len(shown) + 1, width_ratios=(1,) * len(shown) + (0.05,),
                                  wspace=0.05)

    # (a) front and saturated pores
    ax = fig.add_subplot(top[0])
    ax.plot(hist.time, hist.front_height, "C0.-", label="front height")
    ax.set_xlabel("time [time]")
    ax.set_ylabel("front height [length]", color="C0")
    ax2 = ax.twinx()
    ax2.plot(hist.time, hist.saturated_pores, "C1.-", label="saturated pores")
    ax2.set_ylabel("saturated pores [-]", color="C1")
    lines = ax.get_lines() + ax2.get_lines()
    ax.legend(lines, [ln.get_label() for ln in lines], fontsize="small")
    ax.set_title("(a) imbibition front")
    ax.grid(True, alpha=0.3)

    # (b) liquid balance
    ax = fig.add_subplot(top[1])
    ax.plot(hist.time, hist.liquid_volume, "C2-", lw=2.5, label="liquid volume")
    ax.plot(hist.time, hist.reservoir_inflow, "k--", lw=1.2,
            label="reservoir inflow (must coincide with liquid volume)")
    gap = np.abs(hist.liquid_volume - hist.reservoir_inflow)
    gap = gap[np.isfinite(gap)]
    ax.set_title("(b) liquid balance" + (f", max |diff| = {gap.max():.3g}" if gap.size else ""))
    ax.set_xlabel("time [time]")
    ax.set_ylabel("volume [length³]")
    ax.legend(fontsize="small", loc="upper left")
    ax.grid(True, alpha=0.3)

    # (c) saturation profiles, common bins over all snapshots
    ax = fig.add_subplot(top[2])
    lo, hi = zip(*(centre_extent(s) for s in snaps))
    zrange = (min(lo), max(hi))
    cmap_t = plt.cm.viridis
    t0, t1, colours = _time_colours([s.time for s in snaps], cmap_t)
    for s, colour in zip(snaps, colours):
        z, sat = saturation_profile(s, bins=bins, zrange=zrange)
        ok = np.isfinite(sat)  # join the bins that hold cells, skipping empty (NaN) ones
        ax.plot(sat[ok], z[ok], "o-", ms=3, lw=1.2, color=colour)
    sm = ScalarMappable(norm=Normalize(t0, t1), cmap=cmap_t)
    fig.colorbar(sm, ax=ax, label="time [time]")
    ax.set_xlim(-0.02, 1.02)
    ax.set_xlabel("saturation, reservoir cells left out [-]")
    ax.set_ylabel("height z [length]")
    ax.set_title("(c) saturation profiles")
    ax.grid(True, alpha=0.3)

    # (d-g) liquid body coloured by P R / gamma, shared colour and size scales
    bodies = []
    for s in shown:
        m = s.liquid
        bodies.append((s, m, reduced_pressure(s, surface_tension, radius)[m]))
    pr = np.concatenate([b[2] for b in bodies])
    pr = pr[np.isfinite(pr)]
    pmin, pmax = (float(pr.min()), float(pr.max())) if pr.size else (-1.0, 0.0)
    if pmax == pmin:
        pmin, pmax = pmin - 0.5, pmax + 0.5
    norm = Normalize(pmin, pmax)
    vols = np.concatenate([b[0].cell_volume[b[1]] for b in bodies])
    vmax = float(vols.max()) if vols.size and vols.max() > 0 else 1.0
    pts = np.concatenate([s.vertex_position for s in shown] + [s.cell_centre for s in shown])
    box_lo, box_hi = pts.min(axis=0), pts.max(axis=0)
    span = np.where(box_hi > box_lo, box_hi - box_lo, 1.0)
    cmap_p = plt.cm.coolwarm
    for i, (s, m, p) in enumerate(bodies):
        ax = fig.add_subplot(bottom[i], projection="3d")
        c = s.cell_centre[m]
        ax.scatter(c[:, 0], c[:, 1], c[:, 2], s=4.0 + 60.0 * s.cell_volume[m] / vmax,
                   c=p, cmap=cmap_p, norm=norm, depthshade=False, edgecolors="none")
        ax.set_xlim(box_lo[0], box_lo[0] + span[0])
        ax.set_ylim(box_lo[1], box_lo[1] + span[1])
        ax.set_zlim(box_lo[2], box_lo[2] + span[2])
        ax.set_box_aspect(tuple(span))
        ax.tick_params(labelsize=6)
        ax.set_xlabel("x [length]", fontsize=7)
        ax.set_ylabel("y [length]", fontsize=7)
        ax.set_zlabel("z [length]", fontsize=7)
        ax.set_title(f"({'defg'[i]}) t = {s.time:.4g}, {int(m.sum())} liquid cells",
                     fontsize=9)
    cax = fig.add_subplot(bottom[len(shown)])
    fig.colorbar(ScalarMappable(norm=norm, cmap=cmap_p), cax=cax, label=r"$P R / \gamma$ [-]")

    title_scenes(fig, [d], f"pressure-driven imbibition, {len(snaps)} snapshots")
    png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(png, dpi=110)
    plt.close(fig)
    return png


def add_commands(sub) -> None:
    """Register the 'imbibition' sub-command on an argparse sub-parser set."""
    s = sub.add_parser("imbibition", help="front, liquid balance, saturation profiles and the "
                                          "liquid body of a pore-model run DIR (PNG)")
    s.add_argument("dir", help="output directory")
    s.add_argument("--png", help="output image (default DIR/imbibition.png)")
    s.add_argument("--gamma", type=float, default=1.0,
                   help="surface tension gamma for P R / gamma (default 1)")
    s.add_argument("--radius", type=float,
                   help="length R for P R / gamma (default: mean grain radius)")
    s.add_argument("--bins", type=int, default=20, help="saturation profile bins (default 20)")


def run_command(args) -> int:
    """Run an 'imbibition' command parsed by :func:`add_commands`."""
    print(plot_imbibition(args.dir, args.png, surface_tension=args.gamma, radius=args.radius,
                          bins=args.bins))
    return 0
