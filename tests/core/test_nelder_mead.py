"""The batched Nelder–Mead ends where scipy's, run frame by frame, ends."""

import numpy as np
from scipy.optimize import minimize

from fixtures.plates import CAMERA, SIDE, random_poses
from spotcal.core import nelder_mead
from spotcal.core.camera import pinhole_rays, undistort_px
from spotcal.localise import thesis as L
from spotcal.localise.pnp import project_dots


def scipy_per_frame(ray, x0, options):
    out = []
    for r, z0 in zip(ray, x0):
        res = minimize(
            lambda z, r=r: L.cost(z[None], r[None], SIDE)[0], z0, method="Nelder-Mead", options=options.scipy_options(3)
        )
        out.append((res.x, res.fun, res.nit))
    return out


def test_same_minimum_as_scipy_on_noisy_frames():
    rng = np.random.default_rng(11)
    px = project_dots(random_poses(40, seed=12, max_tilt_deg=30), CAMERA, SIDE) + rng.normal(0, 1, (40, 4, 2))
    ideal = undistort_px(CAMERA, px)
    ray = pinhole_rays(CAMERA, ideal)
    x0 = L.start_depths(ideal, CAMERA, SIDE)[:, :3]
    batched = nelder_mead.minimize(L.cost, x0, (ray, np.full(40, SIDE)), L.NM_OPTIONS)
    reference = scipy_per_frame(ray, x0, L.NM_OPTIONS)
    np.testing.assert_allclose(batched.x, [r[0] for r in reference], rtol=0, atol=1e-9)
    np.testing.assert_allclose(batched.fun, [r[1] for r in reference], rtol=1e-9, atol=1e-15)


def test_iteration_limit_counts_as_scipy():
    """With few iterations allowed both stop at the same, unconverged, simplex."""

    def rosen(x):
        return np.sum(100 * (x[:, 1:] - x[:, :-1] ** 2) ** 2 + (1 - x[:, :-1]) ** 2, axis=1)

    x0 = np.array([[-1.2, 1.0, 0.5], [0.0, 0.0, 0.0], [2.0, -1.0, 3.0]])
    options = nelder_mead.Options(xatol=1e-8, fatol=1e-8, maxiter=37)
    batched = nelder_mead.minimize(rosen, x0, (), options)
    for k, start in enumerate(x0):
        ref = minimize(lambda x: rosen(x[None])[0], start, method="Nelder-Mead", options=options.scipy_options(3))
        np.testing.assert_array_equal(batched.x[k], ref.x)
        assert batched.iterations[k] == ref.nit
    assert not batched.converged.any()
