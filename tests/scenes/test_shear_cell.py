"""The plane shear cell of the chapter's Sec. 4.1 (issue 3, test 5), scaled down
(tests/scenes/shear_cell_small.yaml: 500 grains of R ~ 0.68 between rough walls, H = 12, the lid
at velocity 1 holding the stress P, Gaussian liquid around mid-height, 3000 steps = shear strain
2.5), at two cohesion numbers eta_coh = 2 pi R gamma / (P R^2):
  P = 150 (eta_coh ~ 0.06): the velocity profile is near linear and the liquid spreads
    diffusively, sigma^2 = sigma0^2 + 4 D strain, with D of the order of the chapter's
    D(A) = 0.633 R^2 / (1 + 2.936 A^(1/3) / R) (Mani et al.);
  P = 1 (eta_coh ~ 9): the wet zone sticks together and moves as a plug (the shear goes to
    the dry zone), and the liquid hardly spreads.
Bounds come from the measured runs (docs/VALIDATION.md gives the numbers) with room for the
scatter of one small cell; what is asserted is the qualitative contrast the chapter reports."""
import h5py
import numpy as np
import pytest

from pendular_scenes import run_ok
from wetcd_post import liquid

HEIGHT, LID_SPEED = 12.0, 1.0


def measure(out):
    fit, profiles = liquid.directory_diffusion(out, wall="lid", bins=12, zrange=(0.0, 13.0))
    later = profiles[1:]
    z = later[0].centres
    occupied = np.all([p.count > 0 for p in later], axis=0)
    vx = np.mean([p.velocity_x for p in later], axis=0)
    q = np.mean([p.bridge_volume for p in later], axis=0)
    inner = occupied & (z > 1.5) & (z < HEIGHT - 1.5)
    linearity = np.corrcoef(z[inner], vx[inner])[0, 1]
    wet = occupied & (q > 0.5 * np.max(q[occupied]))
    wet_shear_rate = np.polyfit(z[wet], vx[wet], 1)[0]
    first = profiles[0]
    per_bridge = np.where(first.bridge_count > 0, 2 * first.bridge_volume / np.maximum(first.bridge_count, 1), 0.0)
    amplitude = liquid.fit_gaussian(first.centres[first.count > 0], per_bridge[first.count > 0]).amplitude
    return fit, linearity, wet_shear_rate, amplitude


def mean_radius(out):
    with h5py.File(sorted(out.glob("snap_*.h5"))[0], "r") as f:
        return float(np.mean(f["/particles/radius"][...]))


@pytest.fixture(scope="module")
def cells(tmp_path_factory, run_wetcd, repo_root):
    scene = repo_root / "tests" / "scenes" / "shear_cell_small.yaml"
    base = tmp_path_factory.mktemp("shear_cell")
    run_ok(run_wetcd, ["run", scene, "--output", base / "confined"])
    run_ok(run_wetcd, ["run", scene, "--output", base / "cohesive", "--set", "walls.1.stress=1.0"])
    return base


def test_high_confinement_shears_linearly_and_spreads_the_liquid_diffusively(cells):
    fit, linearity, wet_shear_rate, amplitude = measure(cells / "confined")
    radius = mean_radius(cells / "confined")
    print(f"confined: D = {fit.diffusion:.4f} +- {fit.diffusion_stderr:.4f}, linearity {linearity:.4f}, "
          f"wet shear rate {wet_shear_rate:.4f}, A = {amplitude:.3e}, R = {radius:.4f}, "
          f"chapter D(A) = {liquid.empirical_diffusion_coefficient(amplitude, radius):.4f}")
    assert linearity > 0.95
    assert fit.diffusion > 2 * fit.diffusion_stderr > 0
    chapter = liquid.empirical_diffusion_coefficient(amplitude, radius)
    assert chapter / 3 < fit.diffusion < 3 * chapter, (fit.diffusion, chapter)


def test_low_confinement_moves_the_wet_zone_as_a_plug(cells):
    fit_c, _, rate_c, _ = measure(cells / "confined")
    fit, linearity, wet_shear_rate, _ = measure(cells / "cohesive")
    print(f"cohesive: D = {fit.diffusion:.4f} +- {fit.diffusion_stderr:.4f}, wet shear rate {wet_shear_rate:.4f}")
    mean_rate = LID_SPEED / HEIGHT
    assert wet_shear_rate < 0.4 * mean_rate
    assert wet_shear_rate < 0.4 * rate_c
    assert fit.diffusion < fit_c.diffusion / 3
