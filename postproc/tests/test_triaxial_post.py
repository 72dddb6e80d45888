"""wetcd_post.triaxial on synthetic runs whose peak states lie on a known Mohr-Coulomb envelope:
the envelope fit, its errors, the one-run cohesionless angle, the compression phase, the scene
reader, the readings of an angle in other stress planes, the errors and the command line."""
import math
from pathlib import Path

import numpy as np
import pytest

from wetcd_post.__main__ import main
from wetcd_post.triaxial import (READINGS, cohesion_from_reading, cohesionless_angle, confining_stress,
                                 envelopes, fit_envelope, liquid_content, parse_scene_text, peak_state,
                                 phi_from_reading, read_run, reading_angle, reading_line)


def mc_sigma1(sigma3, phi_deg, c):
    """sigma_1 at failure of a Mohr-Coulomb material in triaxial compression."""
    s, co = math.sin(math.radians(phi_deg)), math.cos(math.radians(phi_deg))
    return sigma3 * (1 + s) / (1 - s) + 2 * c * co / (1 - s)


SCENE = """# resolved by wetcd
name: triaxial
walls:
  - {name: x0, point: [0, 0, 0], normal: [1, 0, 0], stress: S, friction: 0}
  - {name: x1, point: [32, 0, 0], normal: [-1, 0, 0], stress: S, friction: 0}
  - {name: y0, point: [0, 0, 0], normal: [0, 1, 0], stress: S, friction: 0}
  - {name: y1, point: [0, 32, 0], normal: [0, -1, 0], stress: S, friction: 0}
  - {name: bottom, point: [0, 0, 0], normal: [0, 0, 1], stress: S, friction: 0}
  - {name: top, point: [0, 0, 32], normal: [0, 0, -1], stress: S, friction: 0}
contact: {friction: 0.3}
LIQUID
# mean grain radius r: 1
"""


def write_run(d: Path, sigma3, sigma1_peak, wc=0.0, scene_sigma3=True, phases=True, prep_q=None, rows=40,
              columns=None):
    """A run directory: a preparation phase (phase 0, 5 rows, q = prep_q) then a compression phase
    whose q rises to sigma1_peak - sigma3 at 40 % of it and softens to 80 % of that."""
    d.mkdir(parents=True)
    liquid = (f"liquid:\n  model: pendular\n  content: {wc!r}\n  surface_tension: 1" if wc > 0
              else "liquid:\n  model: none\n  content: 0")
    scene = SCENE.replace("LIQUID", liquid)
    scene = scene.replace("stress: S", f"stress: {sigma3!r}" if scene_sigma3 else "velocity: [0, 0, 0]")
    (d / "scene.resolved.yaml").write_text(scene)
    q_peak = sigma1_peak - sigma3
    ea = np.linspace(0, 0.2, rows)
    k = max(1, int(0.4 * (rows - 1)))
    with np.errstate(all="ignore"):
        q = np.where(np.arange(rows) <= k, q_peak * np.sin(0.5 * math.pi * np.arange(rows) / k),
                     q_peak * (1 - 0.2 * (np.arange(rows) - k) / max(1, rows - 1 - k)))
    q[min(k, rows - 1)] = q_peak
    if rows < 3:
        q = np.linspace(0, q_peak, rows)
    s3 = np.full(rows, float(sigma3))
    cols = {"step": np.arange(rows), "time": np.arange(rows) * 0.1, "sigma_1": s3 + q, "sigma_3": s3, "q": q,
            "p": s3 + q / 3, "axial_strain": ea, "volumetric_strain": 0.05 * ea - 0.1 * ea ** 2,
            "solid_fraction": np.full(rows, 0.6), "phase": np.ones(rows)}
    if phases:
        n0 = 5
        pq = np.full(n0, q_peak * 3 if prep_q is None else prep_q)
        pre = {"step": np.arange(n0), "time": np.zeros(n0), "sigma_1": np.full(n0, float(sigma3)) + pq, "sigma_3": np.full(n0, float(sigma3)), "q": pq,
               "p": np.full(n0, float(sigma3)) + pq / 3, "axial_strain": np.full(n0, 0.5), "volumetric_strain": np.zeros(n0),
               "solid_fraction": np.full(n0, 0.55), "phase": np.zeros(n0)}
        cols = {n: np.concatenate([pre[n], cols[n]]) for n in cols}
        cols["step"] = np.arange(len(cols["step"]))
    else:
        del cols["phase"]
    if columns is not None:
        cols = {n: v for n, v in cols.items() if n in columns}
    with open(d / "series.csv", "w") as f:
        f.write(",".join(cols) + "\n")
        for r in range(len(cols["step"])):
            f.write(",".join(str(int(v[r])) if n == "step" else repr(float(v[r])) for n, v in cols.items()) + "\n")
    return d


def sweep(tmp_path, phi=30.0, cohesion=2.0, sigmas=(20, 40, 60), wc=0.0, noise=None, tag=""):
    dirs = []
    for k, s3 in enumerate(sigmas):
        s1 = mc_sigma1(s3, phi, cohesion) + (0 if noise is None else noise[k])
        dirs.append(write_run(tmp_path / f"s{s3:g}_w{100 * wc:g}{tag}", s3, s1, wc))
    return dirs


def test_fit_recovers_the_envelope(tmp_path):
    runs = [read_run(d) for d in sweep(tmp_path)]
    assert [r.sigma3 for r in runs] == [20, 40, 60] and all(r.wc == 0 for r in runs)
    (e,) = envelopes(runs)
    assert e.n == 3 and e.sigma3 == [20, 40, 60]
    assert e.phi == pytest.approx(30.0, abs=1e-9)
    assert e.c == pytest.approx(2.0, abs=1e-9)
    assert e.slope == pytest.approx(0.5, abs=1e-12)
    assert e.intercept == pytest.approx(2 * math.cos(math.radians(30)), abs=1e-9)
    assert e.phi_err == pytest.approx(0, abs=1e-6) and e.c_err == pytest.approx(0, abs=1e-6)


def test_fit_groups_by_liquid_content(tmp_path):
    dirs = sweep(tmp_path, 30, 0.0, wc=0.0) + sweep(tmp_path, 28, 3.5, wc=0.01)
    runs = [read_run(d) for d in dirs]
    envs = envelopes(runs)
    assert [e.wc for e in envs] == [0.0, 0.01]
    assert envs[0].phi == pytest.approx(30, abs=1e-9) and envs[0].c == pytest.approx(0, abs=1e-9)
    assert envs[1].phi == pytest.approx(28, abs=1e-9) and envs[1].c == pytest.approx(3.5, abs=1e-9)


def test_two_confining_stresses_have_no_error_estimate(tmp_path):
    runs = [read_run(d) for d in sweep(tmp_path, sigmas=(20, 60))]
    (e,) = envelopes(runs)
    assert e.phi == pytest.approx(30, abs=1e-9) and e.c == pytest.approx(2, abs=1e-9)
    assert math.isnan(e.phi_err) and math.isnan(e.c_err)
    one = fit_envelope([mc_sigma1(20, 30, 2)], [20])
    assert math.isnan(one.phi) and math.isnan(one.c) and one.n == 1


def test_noisy_fit_errors_bracket_the_truth(tmp_path):
    rng = np.random.default_rng(7)
    sigmas = tuple(range(10, 110, 10))
    noise = rng.normal(0, 1.5, len(sigmas))
    runs = [read_run(d) for d in sweep(tmp_path, 30, 2, sigmas=sigmas, noise=noise)]
    (e,) = envelopes(runs)
    assert e.phi_err > 0 and e.c_err > 0
    assert abs(e.phi - 30) < 3 * e.phi_err
    assert abs(e.c - 2) < 3 * e.c_err
    # the propagated errors against a direct Monte Carlo over the regression's covariance
    ab = rng.multivariate_normal([e.slope, e.intercept], e.covariance, 200000)
    phi = np.degrees(np.arcsin(ab[:, 0]))
    c = ab[:, 1] / np.sqrt(1 - ab[:, 0] ** 2)
    assert np.std(phi) == pytest.approx(e.phi_err, rel=0.02)
    assert np.std(c) == pytest.approx(e.c_err, rel=0.02)


def test_cohesionless_angle_of_one_run(tmp_path):
    s1 = mc_sigma1(40, 30, 0)  # 120
    assert cohesionless_angle(s1, 40) == pytest.approx(30, abs=1e-12)
    d = write_run(tmp_path / "r", 40, mc_sigma1(40, 30, 2))
    pk = peak_state(read_run(d))
    expected = math.degrees(math.asin((pk.sigma_1 - pk.sigma_3) / (pk.sigma_1 + pk.sigma_3)))
    assert pk.cohesionless_angle == pytest.approx(expected, abs=1e-12)
    assert pk.cohesionless_angle > 30  # cohesion read as friction
    assert pk.q_max == pytest.approx(mc_sigma1(40, 30, 2) - 40, abs=1e-12)
    assert cohesionless_angle(3.0, 1.0) == pytest.approx(30, abs=1e-12)


def test_compression_phase_only(tmp_path):
    d = write_run(tmp_path / "r", 20, 70, prep_q=500.0)
    run = read_run(d)
    assert run.phase == 1 and run.q.size == 40
    pk = peak_state(run)
    assert pk.q_max == pytest.approx(50) and pk.sigma_1 == pytest.approx(70) and pk.sigma_3 == pytest.approx(20)
    assert pk.axial_strain == pytest.approx(0.2 * 15 / 39)
    assert run.axial_strain[0] == 0  # the phase's own strains, not phase 0's 0.5


def test_no_protocol_uses_all_rows_and_sigma3_from_series(tmp_path):
    d = write_run(tmp_path / "r", 20, 70, phases=False, scene_sigma3=False)
    run = read_run(d)
    assert run.q.size == 40 and run.phase == 0
    assert run.sigma3_from_series and run.sigma3 == 20


def test_sigma_from_p_and_q(tmp_path):
    d = write_run(tmp_path / "r", 20, 70, columns=("step", "q", "p", "axial_strain", "phase"))
    pk = peak_state(read_run(d))
    assert pk.sigma_1 == pytest.approx(70, abs=1e-12) and pk.sigma_3 == pytest.approx(20, abs=1e-12)


def test_scene_reader():
    text = """# comment
walls:
  - name: x0
    normal: [1, 0, 0]   # along x
    stress: 40
  - {name: "y1", normal: [0, -1, 0], stress: 40.0}
  - name: top
    normal: [0, 0, -1]
    strain_rate: 1e-3
  - {name: bottom, normal: [0, 0, 1], stress: 99}
liquid:
  model: pendular
  content: 0.015
protocol:
  - {name: prepare, steps: 10}
  - name: compress
    zero_strain: true
"""
    scene = parse_scene_text(text)
    assert scene["walls"][0] == {"name": "x0", "normal": [1, 0, 0], "stress": 40}
    assert float(scene["walls"][2]["strain_rate"]) == 1e-3  # (YAML 1.1: "1e-3" is a string)
    assert scene["protocol"][1] == {"name": "compress", "zero_strain": True}
    assert liquid_content(scene) == 0.015
    assert confining_stress(scene) == 40
    assert liquid_content(parse_scene_text("liquid: {model: none, content: 0.2}")) == 0
    assert liquid_content(parse_scene_text("liquid: {model: pendular}")) == 0
    assert liquid_content(parse_scene_text("name: dry")) == 0
    assert confining_stress(parse_scene_text("walls:\n- {name: b, normal: [0, 0, 1], stress: 5}")) is None


@pytest.mark.parametrize("phi", [10.0, 25.0, 30.0, 35.9, 45.0])
def test_readings_round_trip(phi):
    for reading in READINGS:
        assert phi_from_reading(reading_angle(phi, reading), reading) == pytest.approx(phi, abs=1e-10)
        slope, intercept = reading_line(phi, reading, c=2.0)
        theta = math.degrees(math.atan(slope))
        assert cohesion_from_reading(theta, intercept, reading) == pytest.approx(2.0, abs=1e-10)


def test_readings_analytic():
    # phi = 30 deg: sin = 1/2, Kp = 3
    assert reading_angle(30, "mohr") == pytest.approx(30, abs=1e-12)
    assert reading_line(30, "tops")[0] == pytest.approx(0.5)
    assert reading_line(30, "p_q")[0] == pytest.approx(1.2)          # M = 6 s / (3 - s)
    assert reading_line(30, "p_t")[0] == pytest.approx(0.6)
    assert reading_line(30, "sigma3_q")[0] == pytest.approx(2.0)     # Kp - 1
    assert reading_angle(30, "sigma3_t") == pytest.approx(45.0)      # (Kp - 1) / 2 = 1
    assert reading_line(30, "sigma3_sigma1")[0] == pytest.approx(3.0)
    # q = M p + q0 and sin(phi) = 3 M / (6 + M)
    M = 1.2
    assert math.sin(math.radians(phi_from_reading(math.degrees(math.atan(M)), "p_q"))) == pytest.approx(3 * M / (6 + M))
    # intercepts for c = 2: sigma1 = Kp sigma3 + 2 c sqrt(Kp), sqrt(Kp) = cos / (1 - sin)
    assert reading_line(30, "sigma3_q", c=2)[1] == pytest.approx(4 * math.sqrt(3))
    assert reading_line(30, "sigma3_sigma1", c=2)[1] == pytest.approx(4 * math.sqrt(3))
    assert reading_line(30, "p_q", c=2)[1] == pytest.approx(6 * 2 * math.cos(math.radians(30)) / 2.5)
    # the lines are those of the peak states themselves
    for reading, (x, y) in {"p_q": (lambda s1, s3: (s1 + 2 * s3) / 3, lambda s1, s3: s1 - s3),
                            "sigma3_t": (lambda s1, s3: s3, lambda s1, s3: (s1 - s3) / 2),
                            "tops": (lambda s1, s3: (s1 + s3) / 2, lambda s1, s3: (s1 - s3) / 2)}.items():
        pts = [(x(mc_sigma1(s3, 25, 2), s3), y(mc_sigma1(s3, 25, 2), s3)) for s3 in (20, 60)]
        slope = (pts[1][1] - pts[0][1]) / (pts[1][0] - pts[0][0])
        m, b = reading_line(25, reading, c=2)
        assert slope == pytest.approx(m, rel=1e-12) and pts[0][1] - slope * pts[0][0] == pytest.approx(b, rel=1e-9)
    with pytest.raises(ValueError, match="unknown reading"):
        reading_angle(30, "nope")


def test_error_messages(tmp_path):
    with pytest.raises(FileNotFoundError, match="run directory not found"):
        read_run(tmp_path / "absent")
    (tmp_path / "empty").mkdir()
    with pytest.raises(FileNotFoundError, match=r"series file not found: .*empty"):
        read_run(tmp_path / "empty")
    d = write_run(tmp_path / "noq", 20, 70, columns=("step", "time", "sigma_1", "sigma_3"))
    with pytest.raises(ValueError, match=r"noq.*series.csv: no column\(s\) \['axial_strain', 'q'\]"):
        read_run(d)
    d = write_run(tmp_path / "short", 20, 70, rows=2)
    with pytest.raises(ValueError, match=r"short.*compression phase \(phase 1.*2 row\(s\), at least 3"):
        read_run(d)
    d = write_run(tmp_path / "noscene", 20, 70)
    (d / "scene.resolved.yaml").unlink()
    with pytest.raises(FileNotFoundError, match=r"scene file not found: .*noscene"):
        read_run(d)


def test_cli(tmp_path, capsys):
    dirs = sweep(tmp_path, 30, 2) + sweep(tmp_path, 30, 4, wc=0.01)
    prefix = tmp_path / "figs" / "tri"
    assert main(["triaxial", *map(str, dirs), "--png-prefix", str(prefix)]) == 0
    out = capsys.readouterr().out
    for name in ("curves", "envelope", "parameters"):
        png = Path(f"{prefix}_{name}.png")
        assert png.is_file() and png.stat().st_size > 1000 and str(png) in out
    assert "Wc(%)  n_sigma3  theta(deg)  c" in out
    assert "0  3  30.00 +- 0.00  2.000 +- 0.000" in out
    assert "1  3  30.00 +- 0.00  4.000 +- 0.000" in out
    assert f"20:{cohesionless_angle(mc_sigma1(20, 30, 2), 20):.2f}" in out
    assert "(sigma3, q/2)" in out and f"0  45.00, {2 * math.sqrt(3):.3f}  63.43, {4 * math.sqrt(3):.3f}" in out
    # default prefix: the first run's parent directory
    assert main(["triaxial", *map(str, dirs[:3])]) == 0
    assert (tmp_path / "triaxial_envelope.png").is_file()
    capsys.readouterr()
    assert main(["triaxial", str(tmp_path / "missing")]) == 1
    assert "run directory not found" in capsys.readouterr().err


# ---- Fig. 20: morphology counts relative to the start of compression --------------------------

FUNICULAR_SCENE = SCENE.replace("name: triaxial", "name: triaxial_funicular").replace(
    "LIQUID", "liquid:\n  model: funicular\n  content: 0.002\n"
              "  source: {kind: condensation, rate: 20, until_content: 0.06}\n"
              "protocol:\n  - {name: condense, until: {steps: 20}}\n"
              "  - {name: compress, zero_strain: true, until: {axial_strain: 0.02}}").replace("stress: S", "stress: 40")

# Hand-worked rows: a condensation phase (phase 0) and the compression (phase 1). The start of
# compression is the condensation's last row (its end; its strain 3e-5 from the walls' first
# positions counts as 0: zero_strain). Relative to it: bridges 1000 -> 1, 0.95, 0.9, 0.8;
# trimers 20 -> 1, 1.1, 1.25, 1.5; pentamers none at the start (no relative count); heptamers
# 4 -> 1, 1, 0.5, 0.25; tetrahedral 5 -> 1, 1, 1.2, 2; large 1 -> 1, 2, 3, 3.
MORPHOLOGY_ROWS = [
    # phase, axial_strain, bridges, trimers, pentamers, heptamers, tetrahedral, large
    (0, 0.0, 700, 3, 1, 0, 0, 0),
    (0, 3e-5, 1000, 20, 0, 4, 5, 1),
    (1, 0.0025, 1000, 20, 0, 4, 5, 1),
    (1, 0.005, 950, 22, 1, 4, 5, 2),
    (1, 0.01, 900, 25, 2, 2, 6, 3),
    (1, 0.02, 800, 30, 3, 1, 10, 3),
]


def write_morphology_run(d: Path, rows=MORPHOLOGY_ROWS, drop=()):
    d.mkdir(parents=True)
    (d / "scene.resolved.yaml").write_text(FUNICULAR_SCENE)
    names = ["step", "sigma_1", "sigma_3", "q", "p", "axial_strain", "volumetric_strain", "phase", "n_bridges",
             "n_trimers", "n_pentamers", "n_heptamers", "n_tetrahedral", "n_large"]
    names = [n for n in names if n not in drop]
    with open(d / "series.csv", "w") as f:
        f.write(",".join(names) + "\n")
        for k, (ph, ea, *n) in enumerate(rows):
            cells = dict(step=10 * k, sigma_1=45.0, sigma_3=40.0, q=5.0, p=41.0 + 2 / 3, axial_strain=ea,
                         volumetric_strain=0.0, phase=ph, n_bridges=n[0], n_trimers=n[1], n_pentamers=n[2],
                         n_heptamers=n[3], n_tetrahedral=n[4], n_large=n[5])
            f.write(",".join(repr(cells[c]) if isinstance(cells[c], float) else str(cells[c]) for c in names) + "\n")
    return d


def test_morphology_relative_to_the_start_of_compression(tmp_path):
    from wetcd_post.triaxial import morphology_run
    r = morphology_run(write_morphology_run(tmp_path / "run"))
    assert r.name == "triaxial_funicular" and r.wc == 0.06 and r.sigma3 == 40
    assert list(r.axial_strain) == [0.0, 0.0025, 0.005, 0.01, 0.02]
    assert r.start == {"n_bridges": 1000, "n_trimers": 20, "n_pentamers": 0, "n_heptamers": 4,
                       "n_tetrahedral": 5, "n_large": 1}
    expect = {"n_bridges": [1, 1, 0.95, 0.9, 0.8], "n_trimers": [1, 1, 1.1, 1.25, 1.5],
              "n_heptamers": [1, 1, 1, 0.5, 0.25], "n_tetrahedral": [1, 1, 1, 1.2, 2], "n_large": [1, 1, 2, 3, 3]}
    for c, v in expect.items():
        np.testing.assert_allclose(r.relative(c), v, rtol=1e-15, atol=0, err_msg=c)
    assert np.all(np.isnan(r.relative("n_pentamers")))


def test_morphology_table_and_figure(tmp_path, capsys):
    d = write_morphology_run(tmp_path / "run")
    assert main(["triaxial", "--morphology", str(d), "--png-prefix", str(tmp_path / "fig")]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("triaxial_funicular: counts relative to the start of compression (Wc = 6 %, sigma3 = 40)")
    assert "bridges 1000, trimers 20, pentamers 0" in out[0]
    # the rows nearest to 0, 0.5, 1, 2 % (3 % lies beyond the last row)
    assert out[2:6] == ["0.0000  1.000  1.000  n/a  1.000  1.000  1.000",
                        "0.0050  0.950  1.100  n/a  1.000  1.000  2.000",
                        "0.0100  0.900  1.250  n/a  0.500  1.200  3.000",
                        "0.0200  0.800  1.500  n/a  0.250  2.000  3.000"]
    assert out[6].endswith("fig_morphology.png") and (tmp_path / "fig_morphology.png").stat().st_size > 0


def test_morphology_needs_the_funicular_columns(tmp_path):
    from wetcd_post.triaxial import morphology_run
    d = write_morphology_run(tmp_path / "run", drop=("n_large",))
    with pytest.raises(ValueError, match="n_large"):
        morphology_run(d)
