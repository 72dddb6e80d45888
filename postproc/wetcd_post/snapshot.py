"""Reader for wetcd HDF5 snapshots and checkpoints (DIR/snap_NNNNNNNN.h5, checkpoint_*.h5).

Layout (datasets over all ranks, in global id order)::

    /            attributes: step, time, dt, version, ranks
    /particles/  id (N) uint64, position (N,3), velocity (N,3), angular_velocity (N,3),
                 radius (N), film_volume (N, liquid scenes)
    /contacts/   ids (M,2), impulse (M,3): what grain ids[0] gives grain ids[1] this step
    /wall_contacts/  particle (K), wall (K, index into /walls), impulse (K,3) on the grain
    /bridges/    ids (B,2), volume (B), pressure (B), force (B)
    /walls/      name, position (W,3), velocity (W,3), force (W,3)

Missing optional groups/datasets read as empty arrays of the right shape (or None for
film_volume and bridges).
"""
from __future__ import annotations

import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import List, Optional, Union

import h5py
import numpy as np

PathLike = Union[str, os.PathLike]

SNAPSHOT_RE = re.compile(r"^snap_(\d{8})\.h5$")


@dataclass
class Particles:
    id: np.ndarray                 # (N,) uint64
    position: np.ndarray           # (N,3)
    velocity: np.ndarray           # (N,3)
    angular_velocity: np.ndarray   # (N,3)
    radius: np.ndarray             # (N,)
    film_volume: Optional[np.ndarray] = None  # (N,), liquid scenes only

    def __len__(self) -> int:
        return int(self.id.shape[0])


@dataclass
class Contacts:
    ids: np.ndarray       # (M,2) global particle ids
    impulse: np.ndarray   # (M,3) what ids[:,0] gives ids[:,1] this step

    def __len__(self) -> int:
        return int(self.ids.shape[0])


@dataclass
class WallContacts:
    particle: np.ndarray  # (K,) global particle id
    wall: np.ndarray      # (K,) index into Walls
    impulse: np.ndarray   # (K,3) on the grain

    def __len__(self) -> int:
        return int(self.particle.shape[0])


@dataclass
class Walls:
    name: List[str]
    position: np.ndarray  # (W,3)
    velocity: np.ndarray  # (W,3)
    force: np.ndarray     # (W,3)

    def __len__(self) -> int:
        return len(self.name)

    def index(self, name: str) -> int:
        return self.name.index(name)


@dataclass
class Bridges:
    ids: np.ndarray       # (B,2)
    volume: np.ndarray    # (B,)
    pressure: np.ndarray  # (B,)
    force: np.ndarray     # (B,)

    def __len__(self) -> int:
        return int(self.ids.shape[0])


@dataclass
class Snapshot:
    path: Path
    step: int
    time: float
    dt: float
    ranks: int
    version: str
    particles: Particles
    contacts: Contacts
    wall_contacts: WallContacts
    walls: Walls
    bridges: Optional[Bridges] = None
    attrs: dict = field(default_factory=dict)  # every root attribute, as read


def _decode(value):
    if isinstance(value, bytes):
        return value.decode("utf-8")
    if isinstance(value, np.ndarray):
        if value.dtype.kind in ("S", "O") and value.size == 1:
            return _decode(value.reshape(-1)[0])
        if value.size == 1:
            return value.reshape(-1)[0].item()
    if isinstance(value, np.generic):
        return value.item()
    return value


def _dataset(group, name: str, shape_tail=(), dtype=np.float64, required=False, where=""):
    if group is not None and name in group:
        arr = np.asarray(group[name][()])
        if arr.ndim == 0:
            arr = arr.reshape(1)
        if shape_tail and arr.size == 0:
            arr = arr.reshape((0,) + tuple(shape_tail))
        if shape_tail and (arr.ndim != 1 + len(shape_tail) or arr.shape[1:] != tuple(shape_tail)):
            raise ValueError(f"{where}/{name}: expected shape (n,{','.join(map(str, shape_tail))}),"
                             f" got {arr.shape}")
        return arr
    if required:
        raise KeyError(f"{where}/{name}: dataset missing")
    return np.zeros((0,) + tuple(shape_tail), dtype=dtype)


def _names(group) -> List[str]:
    if group is None or "name" not in group:
        return []
    raw = group["name"][()]
    if isinstance(raw, (bytes, str)):
        raw = [raw]
    return [_decode(v) if isinstance(v, bytes) else str(v) for v in np.asarray(raw).reshape(-1)]


def read_snapshot(path: PathLike) -> Snapshot:
    """Read one snapshot or checkpoint file into a :class:`Snapshot`."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"snapshot file not found: {path}")
    with h5py.File(path, "r") as f:
        attrs = {k: _decode(v) for k, v in f.attrs.items()}
        for key in ("step", "time", "dt"):
            if key not in attrs:
                raise KeyError(f"{path}: root attribute '{key}' missing")
        g = f.get("particles")
        if g is None:
            raise KeyError(f"{path}: group /particles missing")
        w = f"{path}:/particles"
        particles = Particles(
            id=_dataset(g, "id", dtype=np.uint64, required=True, where=w),
            position=_dataset(g, "position", (3,), required=True, where=w),
            velocity=_dataset(g, "velocity", (3,), required=True, where=w),
            angular_velocity=_dataset(g, "angular_velocity", (3,), where=w),
            radius=_dataset(g, "radius", required=True, where=w),
            film_volume=np.asarray(g["film_volume"][()]) if "film_volume" in g else None,
        )
        n = len(particles)
        if particles.angular_velocity.shape[0] == 0 and n:
            particles.angular_velocity = np.zeros((n, 3))
        for name in ("position", "velocity", "angular_velocity", "radius"):
            if getattr(particles, name).shape[0] != n:
                raise ValueError(f"{w}/{name}: {getattr(particles, name).shape[0]} rows, "
                                 f"id has {n}")

        g = f.get("contacts")
        w = f"{path}:/contacts"
        contacts = Contacts(ids=_dataset(g, "ids", (2,), dtype=np.uint64, where=w),
                            impulse=_dataset(g, "impulse", (3,), where=w))
        if contacts.ids.shape[0] != contacts.impulse.shape[0]:
            raise ValueError(f"{w}: ids has {contacts.ids.shape[0]} rows, "
                             f"impulse {contacts.impulse.shape[0]}")

        g = f.get("wall_contacts")
        w = f"{path}:/wall_contacts"
        wall_contacts = WallContacts(particle=_dataset(g, "particle", dtype=np.uint64, where=w),
                                     wall=_dataset(g, "wall", dtype=np.int64, where=w),
                                     impulse=_dataset(g, "impulse", (3,), where=w))

        g = f.get("walls")
        w = f"{path}:/walls"
        walls = Walls(name=_names(g), position=_dataset(g, "position", (3,), where=w),
                      velocity=_dataset(g, "velocity", (3,), where=w),
                      force=_dataset(g, "force", (3,), where=w))

        bridges = None
        g = f.get("bridges")
        if g is not None:
            w = f"{path}:/bridges"
            bridges = Bridges(ids=_dataset(g, "ids", (2,), dtype=np.uint64, where=w),
                              volume=_dataset(g, "volume", where=w),
                              pressure=_dataset(g, "pressure", where=w),
                              force=_dataset(g, "force", where=w))

    return Snapshot(path=path, step=int(attrs["step"]), time=float(attrs["time"]),
                    dt=float(attrs["dt"]), ranks=int(attrs.get("ranks", 1)),
                    version=str(attrs.get("version", "")), particles=particles,
                    contacts=contacts, wall_contacts=wall_contacts, walls=walls,
                    bridges=bridges, attrs=attrs)


def list_snapshots(directory: PathLike) -> List[Path]:
    """The snap_NNNNNNNN.h5 files of an output directory, sorted by step."""
    d = Path(directory)
    if not d.is_dir():
        raise FileNotFoundError(f"output directory not found: {d}")
    found = [(int(m.group(1)), p) for p in d.iterdir()
             if p.is_file() and (m := SNAPSHOT_RE.match(p.name))]
    return [p for _, p in sorted(found)]


def contact_forces(snap: Snapshot) -> np.ndarray:
    """(M,3) contact forces, force = impulse / dt (what ids[:,0] exerts on ids[:,1])."""
    if not snap.dt > 0:
        raise ValueError(f"{snap.path}: dt = {snap.dt}, cannot convert impulses to forces")
    return snap.contacts.impulse / snap.dt


def wall_contact_forces(snap: Snapshot) -> np.ndarray:
    """(K,3) wall-contact forces on the grains, force = impulse / dt."""
    if not snap.dt > 0:
        raise ValueError(f"{snap.path}: dt = {snap.dt}, cannot convert impulses to forces")
    return snap.wall_contacts.impulse / snap.dt
