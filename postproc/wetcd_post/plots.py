"""Figures of a wetcd run: the time series and a projected view of one snapshot."""
from __future__ import annotations

import os
from pathlib import Path
from typing import Iterable, Optional, Sequence, Union

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import EllipseCollection  # noqa: E402

from .series import read_series  # noqa: E402
from .snapshot import read_snapshot  # noqa: E402

PathLike = Union[str, os.PathLike]

#: Default panels: (column, y label with its unit, log scale). wetcd has no unit system of its
#: own: a quantity is in the units the scene's numbers are in (docs/SCENES.md), so the labels
#: name the dimension (length, time, mass), and "-" a number without unit.
DEFAULT_PANELS = (
    ("kinetic_energy", "kinetic energy [mass length²/time²]", True),
    ("iterations", "solver iterations [-]", False),
    ("residual", "solver residual [-]", True),
    ("contacts", "contacts [-]", False),
    ("max_overlap", "max overlap [length]", False),
)
#: Units of the other columns a panel of their own may show (``--columns``).
COLUMN_UNITS = {
    "step": "-", "time": "time", "dt": "time", "iterations": "-", "residual": "-", "contacts": "-",
    "wall_contacts": "-", "kinetic_energy": "mass length²/time²",
    "rotational_energy": "mass length²/time²", "max_overlap": "length", "imbalance": "-",
    "migrated": "-", "neighbour_rebuilds": "-", "wall_seconds": "s", "stress_xx": "force/length²", "stress_yy": "force/length²",
    "stress_zz": "force/length²", "liquid_volume": "length³", "solid_fraction": "-", "phase": "-",
}
LOG_COLUMNS = {"kinetic_energy", "residual"}
AXES = {"x": 0, "y": 1, "z": 2}


def title_scenes(fig, directories: Sequence[PathLike], what: str) -> None:
    """A figure's title naming the scene(s) of its run directories: ``scene NAME: what``."""
    names = list(dict.fromkeys(scene_name(d) for d in directories))
    fig.suptitle(f"scene{'s' if len(names) > 1 else ''} {', '.join(names)}: {what}")


def column_label(column: str) -> str:
    """A column's name with its unit, e.g. ``wall.floor.force [force]``."""
    if column in COLUMN_UNITS:
        return f"{column} [{COLUMN_UNITS[column]}]"
    if column.startswith("wall.") and column.endswith(".force"):
        return f"{column} [force]"
    if column.startswith("wall.") and column.endswith(".position"):
        return f"{column} [length]"
    return column


def scene_name(directory: PathLike) -> str:
    """The scene's name, from DIR/scene.resolved.yaml (``name:``); else the directory's name."""
    d = Path(directory)
    d = d if d.is_dir() else d.parent
    resolved = d / "scene.resolved.yaml"
    if resolved.is_file():
        for line in resolved.read_text(errors="replace").splitlines():
            if line.startswith("name:"):
                name = line[5:].strip().strip("'\"")
                if name:
                    return name
    return d.resolve().name or str(d)


def _plot_line(ax, t, y, label, log):
    y = np.asarray(y, dtype=float)
    if log:
        positive = np.isfinite(y) & (y > 0)
        if positive.any():
            ax.set_yscale("log")
            y = np.where(positive, y, np.nan)
    ax.plot(t, y, label=label, lw=1.2)


def plot_series(directory: PathLike, png: Optional[PathLike] = None,
                columns: Optional[Sequence[str]] = None) -> Path:
    """Multi-panel figure of series.csv against time; returns the PNG path.

    Default panels: kinetic energy (log), iterations, residual (log), contacts, max_overlap,
    every wall.NAME.force column (one panel), and the stress diagonal / liquid volume when
    present. ``columns`` instead gives one panel per named column. ``png`` defaults to
    DIR/series.png (or next to the CSV when a file is given).
    """
    data = read_series(directory)
    src = Path(directory)
    out_dir = src if src.is_dir() else src.parent
    png = Path(png) if png is not None else out_dir / "series.png"
    if "time" not in data:
        raise ValueError(f"{directory}: series.csv has no 'time' column")
    t = data["time"]

    panels = []  # (title, [(column, label)], log)
    if columns is not None:
        missing = [c for c in columns if c not in data]
        if missing:
            raise KeyError(f"series.csv has no column(s) {missing}; available: {list(data)}")
        panels = [(column_label(c), [(c, c)], c in LOG_COLUMNS) for c in columns]
    else:
        for col, label, log in DEFAULT_PANELS:
            if col in data:
                panels.append((label, [(col, col)], log))
        forces = [c for c in data if c.startswith("wall.") and c.endswith(".force")]
        if forces:
            panels.append(("wall force, normal [force]", [(c, c[5:-6]) for c in forces], False))
        stress = [c for c in ("stress_xx", "stress_yy", "stress_zz") if c in data]
        if stress:
            panels.append(("stress diagonal [force/length²]", [(c, c) for c in stress], False))
        if "liquid_volume" in data:
            panels.append(("liquid volume [length³]", [("liquid_volume", "liquid_volume")], False))
    if not panels:
        raise ValueError(f"{directory}: nothing to plot, columns are {list(data)}")

    ncols = 2 if len(panels) > 3 else 1
    nrows = (len(panels) + ncols - 1) // ncols
    fig, axes = plt.subplots(nrows, ncols, figsize=(6.0 * ncols, 2.6 * nrows + 0.6),
                             sharex=True, squeeze=False)
    flat = axes.ravel()
    for ax, (title, lines, log) in zip(flat, panels):
        for col, label in lines:
            _plot_line(ax, t, data[col], label, log)
        ax.set_ylabel(title)
        ax.grid(True, which="both", alpha=0.3)
        if len(lines) > 1 or (lines and lines[0][1] != lines[0][0]):
            ax.legend(fontsize="small")
    for ax in flat[len(panels):]:
        ax.set_visible(False)
    for c in range(ncols):
        # the lowest visible axes of each column gets the time label
        visible = [axes[r, c] for r in range(nrows) if axes[r, c].get_visible()]
        if visible:
            visible[-1].set_xlabel("time [time]")
            visible[-1].xaxis.set_tick_params(labelbottom=True)
    fig.suptitle(f"scene {scene_name(out_dir)}: {len(t)} output steps")
    fig.tight_layout()
    png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(png, dpi=120)
    plt.close(fig)
    return png


def _select(position, radius, k):
    """Indices to draw and whether a slab was cut: the slab of thickness 4 mean radii around
    the middle along axis k for a 3-D packing, else all particles (thin packing)."""
    n = position.shape[0]
    if n == 0:
        return np.arange(0), False
    depth = position[:, k]
    rmean = float(np.mean(radius))
    lo, hi = float(depth.min()), float(depth.max())
    if hi - lo <= 4.0 * rmean:
        return np.arange(n), False
    mid = 0.5 * (lo + hi)
    sel = np.flatnonzero(np.abs(depth - mid) <= 2.0 * rmean)
    if sel.size == 0:
        return np.arange(n), False
    return sel, True


def plot_snapshot(h5: PathLike, png: Optional[PathLike] = None, axis: str = "y",
                  cmap: str = "viridis") -> Path:
    """Particles as circles of their radius projected onto the plane normal to ``axis``,
    coloured by speed |v|; returns the PNG path (default: the .h5 path with .png suffix).

    For a 3-D packing (spread along ``axis`` above 4 mean radii) only the slab of thickness
    4 mean radii around the middle is drawn; otherwise all particles, far ones first.
    """
    if axis not in AXES:
        raise ValueError(f"axis must be one of x, y, z, got '{axis}'")
    snap = read_snapshot(h5)
    png = Path(png) if png is not None else Path(h5).with_suffix(".png")
    k = AXES[axis]
    u, v = [i for i in range(3) if i != k]
    names = "xyz"
    p = snap.particles
    sel, slab = _select(p.position, p.radius, k)
    # draw far particles first (viewer on the +axis side: larger depth is nearer)
    sel = sel[np.argsort(p.position[sel, k], kind="stable")]
    pos = p.position[sel]
    rad = p.radius[sel]
    speed = np.linalg.norm(p.velocity[sel], axis=1) if sel.size else np.zeros(0)

    fig, ax = plt.subplots(figsize=(7.5, 6.5))
    if sel.size:
        coll = EllipseCollection(2 * rad, 2 * rad, np.zeros_like(rad), units="xy",
                                 offsets=pos[:, [u, v]], offset_transform=ax.transData,
                                 cmap=cmap, edgecolors="k", linewidths=0.3)
        coll.set_array(speed)
        vmax = float(speed.max()) if speed.size else 0.0
        coll.set_clim(0.0, vmax if vmax > 0 else 1.0)
        ax.add_collection(coll)
        cb = fig.colorbar(coll, ax=ax, shrink=0.85)
        cb.set_label("speed |v| [length/time]")
        pad = float(rad.max())
        ax.set_xlim(pos[:, u].min() - pad, pos[:, u].max() + pad)
        ax.set_ylim(pos[:, v].min() - pad, pos[:, v].max() + pad)
    ax.set_aspect("equal")
    ax.set_xlabel(f"{names[u]} [length]")
    ax.set_ylabel(f"{names[v]} [length]")
    what = (f"slab |{axis} - mid| <= 2 mean radii, {sel.size} of {len(p)} particles" if slab
            else f"{len(p)} particles")
    name = snap.attrs.get("scene_name") or scene_name(Path(h5).parent)
    ax.set_title(f"scene {name}, step {snap.step}, t = {snap.time:.6g}: {what}", fontsize="medium")
    fig.tight_layout()
    png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(png, dpi=120)
    plt.close(fig)
    return png
