"""Batched Nelder–Mead (spotcal.core.nelder_mead) against scipy's, frame by frame, on §3.2 frames.

Prints the time per frame of each, measured in this run, their ratio (goal ≥ 20×), and the
largest difference of the minima found; then, on the same kind of frames, the error of §3.2
(with and without undistortion), of IPPE-square, and the minimisation error against the thesis's
max_error = 3.9 (cm², docs/localisation.md), by distance.
Usage: .venv/bin/python benchmarks/localise.py [frames]
"""

import sys
import time

import numpy as np
from scipy.optimize import minimize
from scipy.spatial.transform import Rotation

from spotcal.core import nelder_mead
from spotcal.core.camera import Camera, pinhole_rays, undistort_px
from spotcal.localise import thesis as L
from spotcal.localise.pnp import ippe_square, project_dots

SIDE = 0.07


def frames(n, seed=0, noise_px=1.0):
    """A lab-like session: plates 0.4-1.2 m away, tilted up to 30°, detection noise (px, 1σ)."""
    rng = np.random.default_rng(seed)
    poses = np.tile(np.eye(4), (n, 1, 1))
    euler = np.column_stack([180 + rng.uniform(-30, 30, n), rng.uniform(-30, 30, n), rng.uniform(-180, 180, n)])
    poses[:, :3, :3] = Rotation.from_euler("xyz", euler, degrees=True).as_matrix()
    z = rng.uniform(0.4, 1.2, n)
    poses[:, :3, 3] = np.column_stack([rng.uniform(-0.15, 0.15, n) * z, rng.uniform(-0.05, 0.2, n) * z, z])
    return project_dots(poses, Camera(), SIDE) + rng.normal(0, noise_px, (n, 4, 2)), poses


def scalar_cost(z, ray):
    """g of one frame without batch overhead: the fairer baseline for scipy (same maths as L.cost)."""
    p = [z[0] * ray[0], z[1] * ray[1], z[2] * ray[2]]
    normal = np.cross(p[1] - p[0], p[2] - p[0])
    p.append(p[0].dot(normal) / ray[3].dot(normal) * ray[3])
    return sum(((np.dot(p[i] - p[j], p[i] - p[j]) - SIDE**2) * L.CM2_PER_M2) ** 2 for i, j in L.SIDES)


def best_of(repeats, fn):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - start)
    return min(times), out


def main(n=1000):
    camera = Camera()
    ideal = undistort_px(camera, frames(n)[0])
    ray = pinhole_rays(camera, ideal)
    x0 = L.start_depths(ideal, camera, SIDE)[:, :3]
    side = np.full(n, SIDE)
    options = L.NM_OPTIONS

    t_batch, batched = best_of(3, lambda: nelder_mead.minimize(L.cost, x0, (ray, side), options))

    def per_frame(cost):
        return [
            minimize(cost, z0, args=(r,), method="Nelder-Mead", options=options.scipy_options(3))
            for r, z0 in zip(ray, x0)
        ]

    baselines = {
        "scipy, frame by frame, spotcal.localise.cost": lambda z, r: L.cost(z[None], r[None], SIDE)[0],
        "scipy, frame by frame, scalar cost": scalar_cost,
    }
    per_batch = t_batch / n * 1e6
    print(f"frames: {n}")
    print(f"{'batched (spotcal.core.nelder_mead)':46s} {per_batch:9.1f} µs/frame")
    for name, cost in baselines.items():
        t_scipy, reference = best_of(1, lambda cost=cost: per_frame(cost))
        dx = np.abs(batched.x - np.array([r.x for r in reference])).max()
        per_scipy = t_scipy / n * 1e6
        print(
            f"{name:46s} {per_scipy:9.1f} µs/frame  speed-up {per_scipy / per_batch:5.1f}x (goal >= 20x)"
            f"  largest difference of the minima {dx:.1e} m"
        )


def accuracy(n, noise_px):
    """Centre error (mm, median) of each method and §3.2's minimisation error, by distance."""
    camera = Camera()
    px, poses = frames(n, seed=1, noise_px=noise_px)
    true_centre = poses[:, :3, 3]
    methods = {
        "§3.2": L.localise(px, camera, SIDE),
        "§3.2 no undistortion": L.localise(px, camera, SIDE, undistort=False),
    }
    centres = {k: v.centre_m for k, v in methods.items()}
    centres["IPPE-square"] = ippe_square(px, camera, SIDE)[:, :3, 3]
    error = methods["§3.2"].error
    print(f"\n{n} frames, {noise_px} px noise: median centre error [mm]; §3.2 minimisation error [cm²]")
    print(f"{'distance [m]':>12s} " + " ".join(f"{k:>20s}" for k in centres) + "   error median  > 3.9")
    z = true_centre[:, 2]
    for lo in (0.4, 0.6, 0.8, 1.0):
        m = (z >= lo) & (z < lo + 0.2)
        errs = [np.median(np.linalg.norm(c[m] - true_centre[m], axis=1)) * 1e3 for c in centres.values()]
        print(
            f"{lo:5.1f}-{lo + 0.2:3.1f}     "
            + " ".join(f"{e:20.2f}" for e in errs)
            + f"   {np.median(error[m]):12.3f}  {np.mean(error[m] > 3.9):5.1%}"
        )


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 1000)
    for noise in (0.0, 0.3, 1.0):
        accuracy(2000, noise)
