"""Triaxial compression of wet and dry samples (chapter Sec. 4.4, Fig. 19): the peak states of
runs at several confining stresses sigma_3 and liquid contents Wc, the Mohr-Coulomb envelope
tau = tan(phi) sigma + c fitted per Wc to the Mohr circles of the peak states, and the readings
of a friction angle in other stress planes (docs/TRIAXIAL.md).

    from wetcd_post.triaxial import read_run, peak_state, fit_envelope, envelopes
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import yaml

from .series import read_series, series_path
from .plots import title_scenes

PathLike = Union[str, os.PathLike]

#: Rows a run's compression phase must hold at least.
MIN_ROWS = 3


# --------------------------------------------------------------------------------------------
# scene.resolved.yaml


def parse_scene_text(text: str) -> Dict[str, object]:
    """The YAML map of a scene file written by wetcd (PyYAML, safe loader). Numbers are read with
    float() where they are used: YAML 1.1 takes an exponent without a dot (1e-3) for a string."""
    try:
        node = yaml.safe_load(text)
    except yaml.YAMLError as e:
        raise ValueError(f"not valid YAML: {e}") from None
    if node is None:
        return {}
    if not isinstance(node, dict):
        raise ValueError("expected a map of scene keys at the top level")
    return node


def read_scene(directory: PathLike) -> Dict[str, object]:
    """DIR/scene.resolved.yaml as a dict."""
    p = Path(directory) / "scene.resolved.yaml"
    if not p.is_file():
        raise FileNotFoundError(f"scene file not found: {p} (the liquid content and the confining "
                                "stress of a triaxial run are read from it)")
    try:
        return parse_scene_text(p.read_text())
    except ValueError as e:
        raise ValueError(f"{p}: {e}") from None


def liquid_content(scene: Dict[str, object]) -> float:
    """Wc as a fraction: liquid.content, 0 for a dry scene (no liquid, model none, no content)."""
    liquid = scene.get("liquid") or {}
    if not isinstance(liquid, dict) or liquid.get("model") in (None, "none"):
        return 0.0
    wc = liquid.get("content")
    return 0.0 if wc is None else float(wc)


def confining_stress(scene: Dict[str, object]) -> Optional[float]:
    """The set stress of the lateral walls (stress walls whose normal is along x or y): their
    mean; None if the scene has none."""
    stresses = []
    for w in scene.get("walls") or []:
        if not isinstance(w, dict) or w.get("stress") is None or w.get("normal") is None:
            continue
        n = np.asarray(w["normal"], dtype=float)
        if n.shape != (3,) or not np.linalg.norm(n) > 0:
            continue
        n = n / np.linalg.norm(n)
        if max(abs(n[0]), abs(n[1])) > 1 - 1e-9:
            stresses.append(float(w["stress"]))
    return float(np.mean(stresses)) if stresses else None


# --------------------------------------------------------------------------------------------
# one run and its peak state

@dataclass
class TriaxialRun:
    """The compression phase of one run (strains counted from the phase's start)."""
    directory: Path
    wc: float                  # liquid content, a fraction
    sigma3: float              # confining stress: the lateral walls' set stress
    phase: int                 # the compression phase's index (0 without a protocol)
    axial_strain: np.ndarray
    volumetric_strain: np.ndarray
    q: np.ndarray
    sigma_1: np.ndarray
    sigma_3: np.ndarray
    sigma3_from_series: bool = False   # no stress walls along x, y in the scene: median of sigma_3

    @property
    def label(self) -> str:
        return f"sigma3 = {self.sigma3:g}, Wc = {100 * self.wc:g} %"


@dataclass
class PeakState:
    """The row of largest q in the compression phase."""
    row: int            # index into the run's compression-phase arrays
    axial_strain: float
    q_max: float
    sigma_1: float
    sigma_3: float

    @property
    def s(self) -> float:
        """Centre of the Mohr circle, (sigma_1 + sigma_3) / 2."""
        return 0.5 * (self.sigma_1 + self.sigma_3)

    @property
    def t(self) -> float:
        """Radius of the Mohr circle (its top), (sigma_1 - sigma_3) / 2."""
        return 0.5 * (self.sigma_1 - self.sigma_3)

    @property
    def cohesionless_angle(self) -> float:
        return cohesionless_angle(self.sigma_1, self.sigma_3)


def read_run(directory: PathLike) -> TriaxialRun:
    """Wc, sigma_3 and the compression-phase arrays of one run directory."""
    d = Path(directory)
    if not d.is_dir():
        raise FileNotFoundError(f"run directory not found: {d}")
    path = series_path(d)
    s = read_series(d)
    missing = [c for c in ("axial_strain", "q") if c not in s]
    if missing:
        raise ValueError(f"{path}: no column(s) {missing}: not a walled sample (a closed wall box "
                         f"writes sigma_1, sigma_3, q, p, axial_strain, volumetric_strain); "
                         f"columns are {list(s)}")
    if "sigma_1" in s and "sigma_3" in s:
        s1, s3 = s["sigma_1"], s["sigma_3"]
    elif "p" in s:  # q = s1 - s3, p = (s1 + 2 s3) / 3
        s3 = s["p"] - s["q"] / 3
        s1 = s3 + s["q"]
    else:
        raise ValueError(f"{path}: no columns sigma_1 and sigma_3 (nor p) for the peak state's Mohr circle")
    n = len(s["q"])
    if "phase" in s and n:
        phases = s["phase"]
        if np.any(~np.isfinite(phases)):
            raise ValueError(f"{path}: column 'phase' has empty or non-finite cells")
        last = int(np.max(phases))
        rows = np.flatnonzero(phases == last)
    else:
        last, rows = 0, np.arange(n)
    if rows.size < MIN_ROWS:
        raise ValueError(f"{path}: the compression phase (phase {last}, the last in the series) has "
                         f"{rows.size} row(s), at least {MIN_ROWS} are needed")
    scene = read_scene(d)
    wc = liquid_content(scene)
    sigma3 = confining_stress(scene)
    from_series = sigma3 is None
    if from_series:
        sigma3 = float(np.nanmedian(s3[rows])) if np.any(np.isfinite(s3[rows])) else math.nan
    ev = s["volumetric_strain"][rows] if "volumetric_strain" in s else np.full(rows.size, math.nan)
    return TriaxialRun(directory=d, wc=wc, sigma3=float(sigma3), phase=last,
                       axial_strain=s["axial_strain"][rows], volumetric_strain=ev, q=s["q"][rows],
                       sigma_1=s1[rows], sigma_3=s3[rows], sigma3_from_series=from_series)


def peak_state(run: TriaxialRun) -> PeakState:
    """The state at q_max of the compression phase (the first row of the largest q)."""
    q = run.q
    if not np.any(np.isfinite(q)):
        raise ValueError(f"{run.directory}: no finite q in the compression phase")
    k = int(np.nanargmax(q))
    return PeakState(row=k, axial_strain=float(run.axial_strain[k]), q_max=float(q[k]),
                     sigma_1=float(run.sigma_1[k]), sigma_3=float(run.sigma_3[k]))


def cohesionless_angle(sigma_1: float, sigma_3: float) -> float:
    """The friction angle (degrees) of one peak state read without cohesion: the line through
    the origin tangent to its Mohr circle, sin(phi) = (sigma_1 - sigma_3) / (sigma_1 + sigma_3)."""
    total = sigma_1 + sigma_3
    if not total > 0:
        return math.nan
    return math.degrees(math.asin(min(1.0, max(-1.0, (sigma_1 - sigma_3) / total))))


# --------------------------------------------------------------------------------------------
# the Mohr-Coulomb envelope

@dataclass
class Envelope:
    """tau = tan(phi) sigma + c tangent to the peak states' Mohr circles of one Wc."""
    wc: float
    sigma3: List[float]            # the runs' confining stresses, ascending
    phi: float                     # degrees
    phi_err: float                 # standard error (degrees); nan with fewer than 3 runs
    c: float
    c_err: float
    slope: float                   # a = sin(phi) of t = a s + b
    intercept: float               # b = c cos(phi)
    covariance: np.ndarray = field(repr=False, default_factory=lambda: np.full((2, 2), math.nan))

    @property
    def n(self) -> int:
        return len(self.sigma3)


def fit_envelope(sigma_1: Sequence[float], sigma_3: Sequence[float], wc: float = math.nan,
                 sigma3: Optional[Sequence[float]] = None) -> Envelope:
    """Mohr-Coulomb envelope of peak states (sigma_1, sigma_3).

    A line tau = tan(phi) sigma + c is tangent to the circle of centre s = (sigma_1 + sigma_3)/2
    and radius t = (sigma_1 - sigma_3)/2 when t = s sin(phi) + c cos(phi): the tops (s, t) of the
    circles lie on a line of slope a = sin(phi) and intercept b = c cos(phi). t is regressed on s
    by least squares; the covariance of (a, b) is RSS / (n - 2) (A^T A)^-1, A = [s, 1].

    Error propagation (first order, the delta method): phi = asin(a), c = b / cos(phi) =
    b / sqrt(1 - a^2), so with J = d(phi, c)/d(a, b) = [[1/sqrt(1-a^2), 0],
    [a b / (1-a^2)^(3/2), 1/sqrt(1-a^2)]] the covariance of (phi, c) is J C J^T:
    err(phi) = err(a) / sqrt(1 - a^2), err(c)^2 = (a b / (1-a^2)^(3/2))^2 var(a)
    + var(b) / (1-a^2) + 2 a b / (1-a^2)^2 cov(a, b). With two runs the line passes through both
    tops and there is no error estimate (nan); with one, nothing is fitted (all nan).
    """
    s1 = np.asarray(sigma_1, dtype=float)
    s3 = np.asarray(sigma_3, dtype=float)
    if s1.shape != s3.shape or s1.ndim != 1:
        raise ValueError("sigma_1 and sigma_3 must be 1-D sequences of equal length")
    stresses = sorted(float(x) for x in (sigma3 if sigma3 is not None else s3))
    nan = math.nan
    n = s1.size
    if n < 2:
        return Envelope(wc, stresses, nan, nan, nan, nan, nan, nan)
    s, t = 0.5 * (s1 + s3), 0.5 * (s1 - s3)
    A = np.column_stack([s, np.ones(n)])
    coef, _, rank, _ = np.linalg.lstsq(A, t, rcond=None)
    if rank < 2:
        raise ValueError("the peak states' circles share one centre: no envelope can be fitted")
    a, b = float(coef[0]), float(coef[1])
    if n > 2:
        rss = float(np.sum((t - A @ coef) ** 2))
        cov = rss / (n - 2) * np.linalg.inv(A.T @ A)
    else:
        cov = np.full((2, 2), nan)
    if not -1 < a < 1:
        return Envelope(wc, stresses, nan, nan, nan, nan, a, b, cov)
    root = math.sqrt(1 - a * a)
    phi, c = math.degrees(math.asin(a)), b / root
    J = np.array([[1 / root, 0.0], [a * b / root ** 3, 1 / root]])
    pc = J @ cov @ J.T
    return Envelope(wc, stresses, phi, math.degrees(math.sqrt(pc[0, 0])), c, math.sqrt(pc[1, 1]), a, b, cov)


def _wc_key(wc: float) -> float:
    return round(wc, 9)


def envelopes(runs: Sequence[TriaxialRun], peaks: Optional[Sequence[PeakState]] = None) -> List[Envelope]:
    """One envelope per liquid content over its runs (ascending Wc)."""
    peaks = list(peaks) if peaks is not None else [peak_state(r) for r in runs]
    groups: Dict[float, List[int]] = {}
    for k, r in enumerate(runs):
        groups.setdefault(_wc_key(r.wc), []).append(k)
    out = []
    for wc in sorted(groups):
        ks = groups[wc]
        out.append(fit_envelope([peaks[k].sigma_1 for k in ks], [peaks[k].sigma_3 for k in ks], wc,
                                [runs[k].sigma3 for k in ks]))
    return out


# --------------------------------------------------------------------------------------------
# readings of a friction angle in other planes

#: A Mohr-Coulomb material (angle phi, cohesion c) in triaxial compression: the peak states lie on
#: a straight line in each of these planes (x, y); its slope is slope(sin phi) and its intercept
#: intercept(sin phi, cos phi) * c. name: (x, y, slope, intercept factor).
READINGS = {
    "mohr": ("sigma", "tau (circles' tangent)", lambda s: s / math.sqrt(1 - s * s), lambda s, co: 1.0),
    "tops": ("s = (sigma1+sigma3)/2", "t = (sigma1-sigma3)/2", lambda s: s, lambda s, co: co),
    "p_q": ("p", "q", lambda s: 6 * s / (3 - s), lambda s, co: 6 * co / (3 - s)),
    "p_t": ("p", "q/2", lambda s: 3 * s / (3 - s), lambda s, co: 3 * co / (3 - s)),
    "sigma3_q": ("sigma3", "q", lambda s: 2 * s / (1 - s), lambda s, co: 2 * co / (1 - s)),
    "sigma3_t": ("sigma3", "q/2", lambda s: s / (1 - s), lambda s, co: co / (1 - s)),
    "sigma3_sigma1": ("sigma3", "sigma1", lambda s: (1 + s) / (1 - s), lambda s, co: 2 * co / (1 - s)),
}

#: Inverse of each slope: sin(phi) from the slope m.
_INVERSE = {
    "mohr": lambda m: m / math.sqrt(1 + m * m),
    "tops": lambda m: m,
    "p_q": lambda m: 3 * m / (6 + m),
    "p_t": lambda m: 3 * m / (3 + m),
    "sigma3_q": lambda m: m / (2 + m),
    "sigma3_t": lambda m: m / (1 + m),
    "sigma3_sigma1": lambda m: (m - 1) / (m + 1),
}


def reading_line(phi_deg: float, reading: str, c: float = 0.0) -> Tuple[float, float]:
    """(slope, intercept) of the peak states of a Mohr-Coulomb material (phi in degrees, cohesion
    c) in the plane of `reading` (a key of READINGS): e.g. p_q: q = M p + q0 with
    M = 6 sin(phi) / (3 - sin(phi)), q0 = 6 c cos(phi) / (3 - sin(phi))."""
    if reading not in READINGS:
        raise ValueError(f"unknown reading '{reading}', expected one of {sorted(READINGS)}")
    s, co = math.sin(math.radians(phi_deg)), math.cos(math.radians(phi_deg))
    _, _, slope, factor = READINGS[reading]
    return slope(s), factor(s, co) * c


def reading_angle(phi_deg: float, reading: str) -> float:
    """theta = atan(slope) in degrees: the angle that tau = tan(theta) sigma + c fitted in the plane
    of `reading` reports for a Mohr-Coulomb angle phi."""
    return math.degrees(math.atan(reading_line(phi_deg, reading)[0]))


def phi_from_reading(theta_deg: float, reading: str) -> float:
    """The Mohr-Coulomb angle phi (degrees) whose peak states have the slope tan(theta) in the
    plane of `reading`; nan where no phi in [0, 90) gives that slope."""
    if reading not in _INVERSE:
        raise ValueError(f"unknown reading '{reading}', expected one of {sorted(READINGS)}")
    s = _INVERSE[reading](math.tan(math.radians(theta_deg)))
    return math.degrees(math.asin(s)) if 0 <= s < 1 else math.nan


def cohesion_from_reading(theta_deg: float, intercept: float, reading: str) -> float:
    """The Mohr-Coulomb cohesion c of a line of slope tan(theta) and this intercept in the plane
    of `reading`."""
    phi = phi_from_reading(theta_deg, reading)
    s, co = math.sin(math.radians(phi)), math.cos(math.radians(phi))
    return intercept / READINGS[reading][3](s, co)


# --------------------------------------------------------------------------------------------
# figures and the table

def _colours(runs: Sequence[TriaxialRun]):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    keys = sorted({_wc_key(r.wc) for r in runs})
    cmap = plt.get_cmap("viridis")
    return {k: cmap(i / max(1, len(keys) - 1) * 0.9) for i, k in enumerate(keys)}


_STYLES = ("-", "--", ":", "-.")


def _style(runs: Sequence[TriaxialRun]):
    stresses = sorted({round(r.sigma3, 9) for r in runs})
    return {s: _STYLES[i % len(_STYLES)] for i, s in enumerate(stresses)}


def _save(fig, png: PathLike, **savefig) -> Path:
    """Lays out, writes (creating the folder) and closes a figure."""
    import matplotlib.pyplot as plt

    fig.tight_layout()
    out = Path(png)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=120, **savefig)
    plt.close(fig)
    return out


def plot_curves(runs: Sequence[TriaxialRun], png: PathLike) -> Path:
    """Fig. 19 a, b: volumetric strain and q against the axial strain, one line per run
    (colour: Wc, line style: sigma3)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    colour, style = _colours(runs), _style(runs)
    fig, (a, b) = plt.subplots(1, 2, figsize=(12, 4.8))
    for r in sorted(runs, key=lambda r: (r.wc, r.sigma3)):
        kw = dict(color=colour[_wc_key(r.wc)], ls=style[round(r.sigma3, 9)], lw=1.1, label=r.label)
        a.plot(r.axial_strain, r.volumetric_strain, **kw)
        b.plot(r.axial_strain, r.q, **kw)
    a.set_xlabel("axial strain eps_a [-]")
    a.set_ylabel("volumetric strain eps_V = (V - V0) / V0 [-]")
    a.set_title("(a) volumetric strain")
    b.set_xlabel("axial strain eps_a [-]")
    b.set_ylabel("q = sigma1 - sigma3 [force/length²]")
    b.set_title("(b) differential stress")
    for ax in (a, b):
        ax.grid(True, alpha=0.3)
    b.legend(fontsize="x-small", ncol=1 + len(runs) // 14, loc="center left", bbox_to_anchor=(1.01, 0.5))
    title_scenes(fig, [r.directory for r in runs], "triaxial compression (Fig. 19 a, b)")
    return _save(fig, png, bbox_inches="tight")


def plot_envelope(runs: Sequence[TriaxialRun], peaks: Sequence[PeakState], envs: Sequence[Envelope],
                  png: PathLike) -> Path:
    """Fig. 19 c: the Mohr circles of the peak states and the fitted envelope of each Wc."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    colour = _colours(runs)
    fig, ax = plt.subplots(figsize=(8, 5.2))
    w = np.linspace(0, math.pi, 181)
    for r, pk in zip(runs, peaks):
        ax.plot(pk.s + pk.t * np.cos(w), pk.t * np.sin(w), color=colour[_wc_key(r.wc)], lw=0.8)
    top = max((pk.sigma_1 for pk in peaks), default=1.0)
    x = np.linspace(0, 1.05 * top, 2)
    for e in envs:
        if not np.isfinite(e.phi):
            continue
        ax.plot(x, math.tan(math.radians(e.phi)) * x + e.c, color=colour[_wc_key(e.wc)], ls="--", lw=1,
                label=f"Wc = {100 * e.wc:g} %: phi = {e.phi:.1f} deg, c = {e.c:.2f}")
    ax.set_xlim(0, 1.05 * top)
    ax.set_ylim(0, None)
    ax.set_aspect("equal")
    ax.set_xlabel("normal stress sigma [force/length²]")
    ax.set_ylabel("shear stress tau [force/length²]")
    ax.set_title("(c) Mohr circles of the peak states, envelopes tau = tan(phi) sigma + c")
    ax.grid(True, alpha=0.3)
    if any(np.isfinite(e.phi) for e in envs):
        ax.legend(fontsize="x-small", loc="upper left")
    title_scenes(fig, [r.directory for r in runs], "Mohr-Coulomb envelopes (Fig. 19 c)")
    return _save(fig, png)


def plot_parameters(runs: Sequence[TriaxialRun], peaks: Sequence[PeakState], envs: Sequence[Envelope],
                    png: PathLike) -> Path:
    """Cohesion c and friction angle phi of the envelopes against Wc (error bars: standard
    errors), with the runs' cohesionless peak angles."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    style = _style(runs)
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2))
    wc = np.array([100 * e.wc for e in envs])
    a.errorbar(wc, [e.c for e in envs], yerr=np.nan_to_num([e.c_err for e in envs]), fmt="o-", capsize=3)
    a.set_xlabel("liquid content Wc [%]")
    a.set_ylabel("cohesion c [force/length²]")
    a.set_title("cohesion of the envelope")
    b.errorbar(wc, [e.phi for e in envs], yerr=np.nan_to_num([e.phi_err for e in envs]), fmt="o-",
               capsize=3, label="envelope phi")
    markers = ("^", "s", "v", "D")
    for i, s3 in enumerate(sorted(style)):
        pts = [(100 * r.wc, pk.cohesionless_angle) for r, pk in zip(runs, peaks) if round(r.sigma3, 9) == s3]
        if pts:
            b.plot(*zip(*sorted(pts)), markers[i % len(markers)], mfc="none",
                   label=f"one run, c = 0: sigma3 = {s3:g}")
    b.set_xlabel("liquid content Wc [%]")
    b.set_ylabel("friction angle [deg]")
    b.set_title("friction angle")
    b.legend(fontsize="x-small")
    for ax in (a, b):
        ax.grid(True, alpha=0.3)
    title_scenes(fig, [r.directory for r in runs], "cohesion and friction angle against liquid content")
    return _save(fig, png)


def _pm(value: float, err: float, digits: int) -> str:
    if not np.isfinite(value):
        return "nan"
    e = "nan" if not np.isfinite(err) else f"{err:.{digits}f}"
    return f"{value:.{digits}f} +- {e}"


def format_tables(runs: Sequence[TriaxialRun], peaks: Sequence[PeakState], envs: Sequence[Envelope]) -> str:
    """The runs' peak states, then the envelope of each Wc."""
    lines = ["run  Wc(%)  sigma3  eps_a(peak)  q_max  sigma_1  sigma_3  phi_peak(c=0, deg)"]
    order = sorted(range(len(runs)), key=lambda k: (runs[k].wc, runs[k].sigma3))
    for k in order:
        r, pk = runs[k], peaks[k]
        note = " (sigma3 from the series)" if r.sigma3_from_series else ""
        lines.append(f"{r.directory}  {100 * r.wc:g}  {r.sigma3:g}  {pk.axial_strain:.4f}  {pk.q_max:.4g}  "
                     f"{pk.sigma_1:.4g}  {pk.sigma_3:.4g}  {pk.cohesionless_angle:.2f}{note}")
    lines.append("")
    lines.append("Wc(%)  n_sigma3  theta(deg)  c  peak angles (c=0) by sigma3")
    for e in envs:
        angles = " ".join(f"{r.sigma3:g}:{pk.cohesionless_angle:.2f}"
                          for r, pk in sorted(zip(runs, peaks), key=lambda x: x[0].sigma3)
                          if _wc_key(r.wc) == _wc_key(e.wc))
        lines.append(f"{100 * e.wc:g}  {e.n}  {_pm(e.phi, e.phi_err, 2)}  {_pm(e.c, e.c_err, 3)}  {angles}")
    fitted = [e for e in envs if np.isfinite(e.phi)]
    if fitted:
        planes = ("sigma3_t", "sigma3_q", "p_q", "p_t")
        lines.append("")
        lines.append("the fitted envelopes read in other planes (docs/TRIAXIAL.md): angle atan(slope) (deg), intercept")
        lines.append("Wc(%)  " + "  ".join(f"({READINGS[r][0]}, {READINGS[r][1]})" for r in planes))
        for e in fitted:
            cells = []
            for r in planes:
                m, b = reading_line(e.phi, r, e.c)
                cells.append(f"{math.degrees(math.atan(m)):.2f}, {b:.3f}")
            lines.append(f"{100 * e.wc:g}  " + "  ".join(cells))
    return "\n".join(lines)


# --------------------------------------------------------------------------------------------
# Fig. 20: the liquid's morphology during the compression

#: The funicular model's morphology counts (series columns, docs/FUNICULAR.md) and their labels.
MORPHOLOGIES = (("n_bridges", "bridges"), ("n_trimers", "trimers"), ("n_pentamers", "pentamers"),
                ("n_heptamers", "heptamers"), ("n_tetrahedral", "tetrahedral"), ("n_large", "large"))


@dataclass
class MorphologyRun:
    """The morphology counts over the compression phase of one run (its last phase)."""
    directory: Path
    name: str                      # the scene's name
    wc: float                      # the content the scene sets out to reach (see morphology_run)
    sigma3: float
    axial_strain: np.ndarray
    counts: Dict[str, np.ndarray]  # column -> counts, one per row
    start: Dict[str, float]        # column -> count at the compression's first row

    def relative(self, column: str) -> np.ndarray:
        """Counts over their value at the compression's start; nan throughout where that is 0."""
        n0 = self.start[column]
        if not n0 > 0:
            return np.full(self.axial_strain.size, math.nan)
        return self.counts[column] / n0


def morphology_run(directory: PathLike) -> MorphologyRun:
    """The compression phase of a funicular triaxial run (the last phase in the series): axial
    strain and the counts of each morphology, from the start of compression. In a protocol the
    start is the previous phase's last row (its end, the state the compression starts from),
    at axial strain 0 where the compression phase has zero_strain (else at the strain the series
    gives it); without an earlier phase, the first row. Wc is the condensation's target
    (liquid.source.until_content) where the scene has one, else liquid.content."""
    run = read_run(directory)  # the compression phase, sigma3, the checks
    d = Path(directory)
    s = read_series(d)
    missing = [c for c, _ in MORPHOLOGIES if c not in s]
    if missing:
        raise ValueError(f"{series_path(d)}: no column(s) {missing}: not a funicular run (liquid.model: "
                         f"funicular writes n_bridges ... n_large)")
    rows = np.flatnonzero(s["phase"] == run.phase) if "phase" in s else np.arange(len(s["q"]))
    scene = read_scene(d)
    strain = run.axial_strain
    if rows[0] > 0:  # the previous phase's end is the compression's start
        phases = scene.get("protocol") or []
        zero = run.phase < len(phases) and isinstance(phases[run.phase], dict) and \
            bool(phases[run.phase].get("zero_strain"))
        strain = np.concatenate([[0.0 if zero else float(s["axial_strain"][rows[0] - 1])], strain])
        rows = np.concatenate([[rows[0] - 1], rows])
    source = ((scene.get("liquid") or {}).get("source") or {}) if isinstance(scene.get("liquid"), dict) else {}
    wc = float(source["until_content"]) if isinstance(source, dict) and source.get("until_content") is not None \
        else run.wc
    counts = {c: np.asarray(s[c][rows], dtype=float) for c, _ in MORPHOLOGIES}
    return MorphologyRun(directory=d, name=str(scene.get("name", d.name)), wc=wc, sigma3=run.sigma3,
                         axial_strain=strain, counts=counts,
                         start={c: float(v[0]) for c, v in counts.items()})


def morphology_table(run: MorphologyRun, strains: Sequence[float] = (0.0, 0.005, 0.01, 0.02, 0.03)) -> str:
    """Relative counts at the rows nearest to the given axial strains (strains beyond the run's
    last row are left out), with the counts at the start."""
    head = "eps_A(row)  " + "  ".join(label for _, label in MORPHOLOGIES)
    lines = [f"{run.name}: counts relative to the start of compression (Wc = {100 * run.wc:g} %, "
             f"sigma3 = {run.sigma3:g}); at the start: " +
             ", ".join(f"{label} {run.start[c]:g}" for c, label in MORPHOLOGIES), head]
    ea = run.axial_strain
    for target in strains:
        if not target <= np.nanmax(ea) + 1e-12:
            continue
        k = int(np.nanargmin(np.abs(ea - target)))
        cells = []
        for c, _ in MORPHOLOGIES:
            r = run.relative(c)[k]
            cells.append("n/a" if not np.isfinite(r) else f"{r:.3f}")
        lines.append(f"{ea[k]:.4f}  " + "  ".join(cells))
    return "\n".join(lines)


def plot_morphology(runs: Sequence[MorphologyRun], png: PathLike) -> Path:
    """Fig. 20 a: each morphology's count over its value at the start of compression, against
    the axial strain (one panel per run). A morphology absent at the start has no relative count
    and is left out (the legend says so)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(runs), figsize=(6.4 * len(runs), 4.6), squeeze=False)
    for ax, run in zip(axes[0], runs):
        for c, label in MORPHOLOGIES:
            n0 = run.start[c]
            if n0 > 0:
                ax.plot(100 * run.axial_strain, run.relative(c), lw=1.2, label=f"{label} (N0 = {n0:g})")
            else:
                ax.plot([], [], " ", label=f"{label}: none at the start")
        ax.axhline(1.0, color="0.6", lw=0.8)
        ax.set_xlabel("axial strain eps_A [%]")
        ax.set_ylabel("N / N0, N0 at the start of compression [-]")
        ax.set_title(f"Wc = {100 * run.wc:g} %, sigma3 = {run.sigma3:g} [force/length²]", fontsize="medium")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="x-small")
    title_scenes(fig, [r.directory for r in runs], "liquid morphologies during compression (Fig. 20)")
    return _save(fig, png)


def add_commands(sub) -> None:
    """Register 'triaxial' on an argparse sub-parser set."""
    s = sub.add_parser("triaxial", help="Fig. 19: peak states, Mohr-Coulomb envelopes per Wc, curves (PNG, table)")
    s.add_argument("dirs", nargs="+", metavar="OUT", help="run directories (one per sigma3 x Wc), e.g. "
                                                          "out/triaxial_sweep/s*_w*")
    s.add_argument("--png-prefix", help="images PREFIX_curves.png, PREFIX_envelope.png, PREFIX_parameters.png "
                                        "(default: triaxial in the first run's parent directory)")
    s.add_argument("--morphology", action="store_true",
                   help="Fig. 20 instead: the funicular morphology counts (n_bridges ... n_large) relative to "
                        "the start of compression against the axial strain, PREFIX_morphology.png and a table")


def run_command(args) -> int:
    if args.morphology:
        runs = [morphology_run(d) for d in args.dirs]
        for r in runs:
            print(morphology_table(r))
        prefix = args.png_prefix or str(Path(args.dirs[0]).resolve().parent / "triaxial")
        print(plot_morphology(runs, f"{prefix}_morphology.png"))
        return 0
    runs = [read_run(d) for d in args.dirs]
    peaks = [peak_state(r) for r in runs]
    envs = envelopes(runs, peaks)
    print(format_tables(runs, peaks, envs))
    prefix = args.png_prefix or str(Path(args.dirs[0]).resolve().parent / "triaxial")
    print(plot_curves(runs, f"{prefix}_curves.png"))
    print(plot_envelope(runs, peaks, envs, f"{prefix}_envelope.png"))
    print(plot_parameters(runs, peaks, envs, f"{prefix}_parameters.png"))
    return 0
