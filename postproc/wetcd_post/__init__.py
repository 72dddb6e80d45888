"""Post-processing of wetcd output directories.

    from wetcd_post import read_series, read_snapshot, list_snapshots, contact_forces
    from wetcd_post import plot_series, plot_snapshot

See docs of each function and the output-directory layout in the project's CONTRACT/docs.
"""
from .series import read_series, series_path
from .snapshot import (Snapshot, Particles, Contacts, WallContacts, Walls, Bridges,
                       read_snapshot, list_snapshots, contact_forces, wall_contact_forces)

__version__ = "0.1.0"


def plot_series(*args, **kwargs):
    """Lazy wrapper around :func:`wetcd_post.plots.plot_series` (imports matplotlib on use)."""
    from .plots import plot_series as _plot_series
    return _plot_series(*args, **kwargs)


def plot_snapshot(*args, **kwargs):
    """Lazy wrapper around :func:`wetcd_post.plots.plot_snapshot` (imports matplotlib on use)."""
    from .plots import plot_snapshot as _plot_snapshot
    return _plot_snapshot(*args, **kwargs)


__all__ = ["read_series", "series_path", "Snapshot", "Particles", "Contacts", "WallContacts",
           "Walls", "Bridges", "read_snapshot", "list_snapshots", "contact_forces",
           "wall_contact_forces", "plot_series", "plot_snapshot"]
