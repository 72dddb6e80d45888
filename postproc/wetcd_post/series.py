"""Reader for DIR/series.csv: one row per output step, a header row naming the columns."""
from __future__ import annotations

import csv
import os
from pathlib import Path
from typing import Dict, Union

import numpy as np

PathLike = Union[str, os.PathLike]

#: Columns read as integers (all others are float64).
INTEGER_COLUMNS = ("step",)


def series_path(path_or_dir: PathLike) -> Path:
    """DIR/series.csv for an output directory, or the path itself if it is a file."""
    p = Path(path_or_dir)
    if p.is_dir():
        p = p / "series.csv"
    if not p.is_file():
        raise FileNotFoundError(f"series file not found: {p}")
    return p


def _to_float(text: str, path: Path, line: int, column: str) -> float:
    text = text.strip()
    if text == "":
        return float("nan")
    try:
        return float(text)
    except ValueError:
        raise ValueError(f"{path}:{line}: column '{column}': expected a number, got '{text}'") \
            from None


def read_series(path_or_dir: PathLike) -> Dict[str, np.ndarray]:
    """Read series.csv into {column name: 1-D array}, in header order.

    ``path_or_dir`` is an output directory (its series.csv is read) or the CSV file itself.
    ``step`` is int64; every other column is float64 (empty cells become NaN). A file with only
    the header gives empty arrays.
    """
    path = series_path(path_or_dir)
    with open(path, newline="") as f:
        rows = [(i + 1, r) for i, r in enumerate(csv.reader(f))
                if r and any(c.strip() for c in r) and not r[0].lstrip().startswith("#")]
    if not rows:
        raise ValueError(f"{path}: empty file, expected a header row naming the columns")
    header = [h.strip() for h in rows[0][1]]
    if len(set(header)) != len(header):
        raise ValueError(f"{path}: duplicate column names in header: {header}")
    data = {name: [] for name in header}
    for line, row in rows[1:]:
        if len(row) != len(header):
            raise ValueError(f"{path}:{line}: {len(row)} fields, header has {len(header)}")
        for name, cell in zip(header, row):
            data[name].append(_to_float(cell, path, line, name))
    out: Dict[str, np.ndarray] = {}
    for name in header:
        values = np.asarray(data[name], dtype=np.float64)
        if name in INTEGER_COLUMNS:
            if np.any(~np.isfinite(values)) or np.any(values != np.round(values)):
                raise ValueError(f"{path}: column '{name}' must hold integers")
            out[name] = values.astype(np.int64)
        else:
            out[name] = values
    return out
