"""Explicit grains (particles.file) and the packing generator agree on what an overlap is: a
packing that the generator grew (overlaps up to its overlap tolerance, 1e-5 r_min) written out as a
grains file reads back and starts from the same grains bit for bit; an overlap beyond 1e-5 r_min
is refused with exit 1 and the figure (docs/SCENES.md, particles.file).
"""
import h5py
import numpy as np
import yaml

# Fixed grains grown to a dense packing between two walls, periodic in x and y: the generator's
# growth leaves overlaps of up to 1e-5 r_min between grains and with the walls.
GENERATED = {
    "name": "grains_file_round_trip",
    "domain": {"min": [0, 0, 0], "max": [8, 8, 8], "periodic": ["x", "y"]},
    "walls": [{"name": "bottom", "point": [0, 0, 0], "normal": [0, 0, 1]},
              {"name": "top", "point": [0, 0, 8], "normal": [0, 0, -1]}],
    "particles": {"density": 1, "fixed": True,
                  "generate": {"count": 150, "radius": 0.5, "solid_fraction": 0.62, "seed": 4}},
    "contact": {"friction": 0.3},
    "time": {"dt": 0.01, "steps": 1},
    "output": {"every": 1, "snapshot_every": 1, "checkpoint_every": 0},
}


def _largest_overlaps(x, r, extent):
    """Largest grain-grain overlap (minimum image in x and y) and grain-wall overlap, by brute force."""
    d = x[:, None, :] - x[None, :, :]
    for a in (0, 1):
        d[..., a] -= extent[a] * np.round(d[..., a] / extent[a])
    dist = np.sqrt(np.sum(d * d, axis=-1))
    gap = dist - (r[:, None] + r[None, :])
    np.fill_diagonal(gap, np.inf)
    walls = np.concatenate([x[:, 2] - r, extent[2] - (x[:, 2] + r)])
    return max(0.0, -gap.min()), max(0.0, -walls.min())


def _snapshot_grains(directory):
    with h5py.File(sorted(directory.glob("snap_*.h5"))[-1], "r") as h:
        ids = np.asarray(h["/particles/id"][...])
        order = np.argsort(ids)
        return (np.asarray(h["/particles/position"][...])[order], np.asarray(h["/particles/radius"][...])[order])


def test_a_generated_packing_reads_back_as_a_grains_file(run_wetcd, tmp_path):
    scene = tmp_path / "generated.yaml"
    scene.write_text(yaml.safe_dump(GENERATED))
    rc, _, err = run_wetcd(["run", scene, "--output", tmp_path / "generated"])
    assert rc == 0, err
    x, r = _snapshot_grains(tmp_path / "generated")
    grain_overlap, wall_overlap = _largest_overlaps(x, r, np.array([8.0, 8.0, 8.0]))
    r_min = r.min()
    print(f"generated: largest overlap {grain_overlap / r_min:.2e} r_min between grains, "
          f"{wall_overlap / r_min:.2e} r_min with a wall")
    # The case the file reader refused before (it allowed 1e-9 r_min), within the generator's bound.
    assert max(grain_overlap, wall_overlap) > 1e-9 * r_min
    assert grain_overlap <= 1e-5 * r_min * (1 + 1e-6) and wall_overlap <= 1e-5 * r_min * (1 + 1e-6)

    grains = tmp_path / "grains.txt"
    grains.write_text("".join(f"{a!r} {b!r} {c!r} {rr!r}\n" for (a, b, c), rr in zip(x.tolist(), r.tolist())))
    from_file = dict(GENERATED, name="grains_file_read_back")
    from_file["particles"] = {"density": 1, "fixed": True, "file": "grains.txt"}
    scene2 = tmp_path / "from_file.yaml"
    scene2.write_text(yaml.safe_dump(from_file))
    rc, _, err = run_wetcd(["run", scene2, "--output", tmp_path / "from_file"])
    assert rc == 0, err
    x2, r2 = _snapshot_grains(tmp_path / "from_file")
    assert np.array_equal(x2, x) and np.array_equal(r2, r)


def _two_grains(tmp_path, overlap_in_r):
    """Two grains of radius 0.5 overlapping by overlap_in_r r (r = 0.5), in a box without walls."""
    r = 0.5
    grains = tmp_path / "two.txt"
    grains.write_text(f"2 2 2 {r!r}\n{2 + 2 * r - overlap_in_r * r!r} 2 2 {r!r}\n")
    scene = {"name": "two_grains", "domain": {"min": [0, 0, 0], "max": [6, 6, 6]},
             "particles": {"density": 1, "file": "two.txt"}, "contact": {"friction": 0.3},
             "time": {"dt": 0.01, "steps": 1}, "output": {"every": 1, "snapshot_every": 0, "checkpoint_every": 0}}
    path = tmp_path / "two.yaml"
    path.write_text(yaml.safe_dump(scene))
    return path


def test_an_overlap_within_the_generators_tolerance_is_accepted(run_wetcd, tmp_path):
    rc, _, err = run_wetcd(["check", _two_grains(tmp_path, 0.5e-5)])
    assert rc == 0, err
    rc, _, err = run_wetcd(["run", _two_grains(tmp_path, 0.5e-5), "--output", tmp_path / "out"])
    assert rc == 0, err


def test_an_overlap_beyond_it_is_refused_with_the_figure(run_wetcd, tmp_path):
    out = tmp_path / "out"
    rc, _, err = run_wetcd(["run", _two_grains(tmp_path, 4e-5), "--output", out])
    assert rc == 1
    assert "'particles.file'" in err and "overlap by" in err and "r_min" in err, err
    # 4e-5 r of radius 0.5 is 2e-5; the message gives the overlap and its multiple of r_min.
    assert "2e-05" in err and "4e-05 r_min" in err, err
    assert not out.exists() or not any(out.iterdir())
