"""Scenes and helpers shared by the scene tests (first written for test_pendular*.py).

Closed forms (Willett et al. 2000), R the pair's harmonic mean radius, s the surface gap:
    F   = 2 pi R gamma cos(theta) / (1 + 1.05 S + 2.5 S^2),  S = s sqrt(R / V)
    s_c = R (1 + theta/2) ((V/R^3)^(1/3) + 0.1 (V/R^3)^(2/3))
"""
import math
import shutil
import subprocess

import h5py
import numpy as np

MPIRUN = shutil.which("mpirun")


def willett_force(volume, gap, radius, theta=0.0, gamma=1.0):
    S = max(gap, 0.0) * math.sqrt(radius / volume)
    return 2 * math.pi * radius * gamma * math.cos(theta) / (1 + 1.05 * S + 2.5 * S * S)


def willett_rupture_gap(volume, radius, theta=0.0):
    v = volume / radius**3
    return radius * (1 + theta / 2) * (v ** (1 / 3) + 0.1 * v ** (2 / 3))


def run_ok(run_wetcd, args, timeout=900):
    rc, out, err = run_wetcd(args, timeout=timeout)
    assert rc == 0, f"wetcd {' '.join(map(str, args))} exited {rc}\n{out[-2000:]}\n{err[-2000:]}"
    return out


def fixed_packing_yaml(name, count, solid_fraction, size, liquid="", steps=1, seed=5):
    """A scene of a fixed random packing between walls at z = 0 and z = size[2], periodic in x
    and y; `liquid` is the scene's liquid block (a YAML line with its newline, or empty)."""
    lx, ly, lz = size
    radius = 0.62 * (solid_fraction * lx * ly * lz / count / (4 / 3 * math.pi)) ** (1 / 3)
    return f"""name: {name}
domain: {{min: [0, 0, 0], max: [{lx}, {ly}, {lz}], periodic: [x, y]}}
walls:
  - {{name: bottom, point: [0, 0, 0], normal: [0, 0, 1]}}
  - {{name: top, point: [0, 0, {lz}], normal: [0, 0, -1]}}
particles:
  density: 1
  fixed: true
  generate: {{count: {count}, radius: {radius:.6f}, solid_fraction: {solid_fraction}, seed: {seed}}}
contact: {{friction: 0}}
{liquid}time: {{dt: 1, steps: {steps}}}
output: {{every: 1}}
"""


def mpirun_ok(wetcd_exe, n, args, timeout=900):
    proc = subprocess.run([MPIRUN, "--oversubscribe", "--allow-run-as-root", "-n", str(n), str(wetcd_exe),
                           *map(str, args)], capture_output=True, text=True, timeout=timeout, stdin=subprocess.DEVNULL)
    assert proc.returncode == 0, (n, proc.stdout[-1000:], proc.stderr[-2000:])
    return proc.stdout


def run_on_ranks(wetcd_exe, ranks, args, timeout=1500):
    """wetcd ARGS alone (ranks == 1) or under mpirun -n RANKS; fails the test unless it exits 0."""
    command = [str(wetcd_exe), *map(str, args)]
    if ranks > 1:
        command = [MPIRUN, "--oversubscribe", "--allow-run-as-root", "-n", str(ranks), *command]
    proc = subprocess.run(command, capture_output=True, text=True, timeout=timeout, stdin=subprocess.DEVNULL)
    assert proc.returncode == 0, (ranks, args, proc.stdout[-1000:], proc.stderr[-2000:])
    return proc.stdout


def read_liquid(path):
    """One snapshot or checkpoint: grains in id order, bridges as written (sorted by ids)."""
    with h5py.File(path, "r") as f:
        ids = f["/particles/id"][...]
        order = np.argsort(ids)
        return {
            "step": int(f.attrs["step"]),
            "id": ids[order],
            "position": f["/particles/position"][...][order],
            "velocity": f["/particles/velocity"][...][order],
            "radius": f["/particles/radius"][...][order],
            "film": f["/particles/film_volume"][...][order],
            "bridge_ids": f["/bridges/ids"][...].reshape(-1, 2),
            "bridge_volume": f["/bridges/volume"][...],
            "bridge_force": f["/bridges/force"][...],
            "bridge_pressure": f["/bridges/pressure"][...],
        }


def snapshots(out):
    return [read_liquid(p) for p in sorted(out.glob("snap_*.h5"))]


def connected_sets(bridge_ids):
    """Index of the connected set of grains (through bridges) of every bridge."""
    parent = {}

    def find(x):
        parent.setdefault(x, x)
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    for a, b in bridge_ids:
        ra, rb = find(int(a)), find(int(b))
        if ra != rb:
            parent[max(ra, rb)] = min(ra, rb)
    return np.array([find(int(a)) for a, _ in bridge_ids])


PULL_SCENE = """\
name: pull
domain: {min: [-20, -20, -20], max: [20, 20, 20]}
particles:
  density: 1
  list: [[-1, 0, 0, 1, -0.5, 0, 0], [1, 0, 0, 1, 0.5, 0, 0]]
contact: {friction: 0.3}
liquid:
  model: pendular
  profile: gaussian
  gaussian_amplitude: 0.005
  gaussian_center: 0
  gaussian_width: 10
solver: {tolerance: 1e-12, max_iterations: 100}
time: {dt: 0.002, steps: 200}
output: {every: 1, snapshot_every: 1}
"""


SHEAR_SCENE = """\
name: shear
domain: {{min: [0, 0, 0], max: [7, 7, 40], periodic: [x, y]}}
particles:
  density: 1
  generate: {{count: {count}, radius: 0.4, radius_max: 0.48, solid_fraction: 0.55, seed: 3,
             region_min: [0, 0, 0], region_max: [7, 7, 8]}}
walls:
  - {{name: floor, point: [0, 0, 0], normal: [0, 0, 1], glue_depth: 0.5}}
  - {{name: lid, point: [0, 0, 8], normal: [0, 0, -1], velocity: [{speed}, 0, 0], stress: 1.0, glue_depth: 0.5}}
contact: {{friction: 0.3}}
liquid:
  model: pendular
  content: 0.01
  redistribution: {rule}
  kappa: {kappa}
solver: {{tolerance: 1e-3, max_iterations: 50}}
time: {{dt: 0.01, steps: {steps}}}
output: {{every: 100, snapshot_every: {snapshot_every}}}
"""


def shear_scene(tmp_path, rule="combined", kappa="0", steps=10000, count=250, snapshot_every=0, speed=2.0,
                name="shear.yaml"):
    path = tmp_path / name
    path.write_text(SHEAR_SCENE.format(rule=rule, kappa=kappa, steps=steps, count=count,
                                       snapshot_every=snapshot_every, speed=speed))
    return path
