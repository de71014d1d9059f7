"""Dot positions in the camera frame from one image: the thesis's own method (§3.2).

Every dot j lies on its viewing ray, ``p_j = z_j · p̃_j`` with ``p̃_j = [x/z, y/z, 1]``
(eq. 13). The unknown depths z1..z3 are found by Nelder–Mead; z4 follows from
planarity in closed form (eq. 22); the cost is g = ‖r‖² (eq. 26) over the four
side residuals of eq. 23.

Units. The thesis writes eq. 23 in sensor units, r = f²·(|p_i − p_j|² − a²), with
a in centimetres (Table 3: ``a=7.0``), and defines the minimisation error as √g/f².
Dividing eq. 23 by f² leaves r in cm², so here:

* ``residuals`` are ``|p_i − p_j|² − a²`` in **cm²**;
* ``g`` = Σ r² in **cm⁴** (the thesis's g / f⁴);
* ``error`` = √g in **cm²** — the thesis's √g/f², compared with ``capture.max_error``
  (3.9 cm² ≈ a side mismatch of 3.9 / (2·7 cm) ≈ 2.8 mm; docs/localisation.md).

Positions are returned in metres in the camera frame; everything is batched over
frames (leading axis n).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core import nelder_mead
from ..core.camera import Camera, pinhole_rays
from ..session.model import Plate
from .pnp import dots_from_pose, ippe_square_both, undistorted_pixels

CM2_PER_M2 = 1e4
# z in metres: 1 µm simplex spread and a g spread far below any real frame's g
NM_OPTIONS = nelder_mead.Options(xatol=1e-6, fatol=1e-12)
SIDES = ((0, 1), (1, 2), (2, 3), (3, 0))  # eq. 23: (1,2), (2,3), (3,4), (4,1)


@dataclass(frozen=True)
class Localised:
    """Per frame: dots (n, 4, 3) metres in the camera frame, g (cm⁴), error = √g (cm²)."""

    dots_m: np.ndarray
    g: np.ndarray
    error: np.ndarray
    converged: np.ndarray

    @property
    def centre_m(self) -> np.ndarray:
        """Thesis footnote 24: the centre is the arithmetic mean of the four dots."""
        return self.dots_m.mean(axis=1)


def z4_from_planarity(z123, ray) -> np.ndarray:
    """Eq. 21-22: depth of dot 4 putting it in the plane of dots 1-3.

    With P_j = z_j p̃_j and n = (P2 − P1) × (P3 − P1) — the thesis's (β, γ, α) —
    eq. 22 reads z4 = (P1 · n) / (p̃4 · n).
    """
    p = z123[:, :, None] * ray[:, :3]
    normal = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.einsum("ij,ij->i", p[:, 0], normal) / np.einsum("ij,ij->i", ray[:, 3], normal)


def depths(z123, ray) -> np.ndarray:
    """z1..z3 (n, 3) -> z1..z4 (n, 4), z4 from eq. 22."""
    return np.column_stack([z123, z4_from_planarity(z123, ray)])


def residuals(z, ray, side_m: float) -> np.ndarray:
    """Eq. 23 divided by f²: squared side length minus a², in cm² (n, 4)."""
    p = z[:, :, None] * ray
    i, j = np.array(SIDES).T
    side2 = np.asarray(side_m, float)[..., None] ** 2
    return (np.sum((p[:, i] - p[:, j]) ** 2, axis=-1) - side2) * CM2_PER_M2


def cost(z123, ray, side_m) -> np.ndarray:
    """Eq. 26: g = ‖r‖² in cm⁴; inf where eq. 22 is undefined (ray 4 parallel to the plane)."""
    g = np.sum(residuals(depths(z123, ray), ray, side_m) ** 2, axis=1)
    return np.where(np.isfinite(g), g, np.inf)


def start_depths(ideal_px, camera: Camera, side_m: float) -> np.ndarray:
    """Eq. 27-32: z_j from the mean pixel distance d_j of dot j to its two neighbours.

    u_j and x'_j are both offsets from the principal point, so in eq. 32
    u_j/x'_j = 1/s_x and z_j = a (fx + fy) / (2 d_j); written so, it has no 0/0
    for a dot on the optical axis.
    """
    px = np.asarray(ideal_px, float)
    to_next = np.linalg.norm(px - np.roll(px, -1, axis=1), axis=-1)
    d = 0.5 * (to_next + np.roll(to_next, 1, axis=1))  # eq. 27
    return side_m * (camera.fx + camera.fy) / (2 * d)


START_POINTS = ("thesis", "thesis+ippe")


def localise(
    pixels_px,
    camera: Camera,
    side_m: float,
    undistort: bool = True,
    options: nelder_mead.Options = NM_OPTIONS,
    starts: str = "thesis",
) -> Localised:
    """§3.2 for every frame at once: pixels (n, 4, 2), dots numbered 1..4, distorted image pixels.

    ``starts="thesis"`` is the thesis exactly (eq. 27-32). g has more than the one
    minimum the thesis assumes: a tilted plate has a mirror-image local minimum
    (docs/localisation.md), so ``"thesis+ippe"`` also starts from the depths of
    both IPPE-square poses and keeps, per frame, the lowest g.
    """
    if starts not in START_POINTS:
        raise ValueError(f"starts must be one of {', '.join(START_POINTS)}, not {starts!r}")
    ideal = undistorted_pixels(pixels_px, camera, undistort)
    ray = pinhole_rays(camera, ideal)
    z0 = [start_depths(ideal, camera, side_m)[:, :3]]
    if starts == "thesis+ippe":
        z0 += _ippe_depths(pixels_px, camera, side_m, undistort)
    n = len(ray)
    x0 = np.concatenate(z0)
    ray_all = np.concatenate([ray] * len(z0))
    result = nelder_mead.minimize(cost, x0, (ray_all, np.full(len(x0), float(side_m))), options)
    best = np.argmin(result.fun.reshape(len(z0), n), axis=0) * n + np.arange(n)
    z = depths(result.x[best], ray)
    return Localised(z[:, :, None] * ray, result.fun[best], np.sqrt(result.fun[best]), result.converged[best])


def _ippe_depths(pixels_px, camera: Camera, side_m: float, undistort: bool) -> list[np.ndarray]:
    dots = Plate(side_m=side_m).dots_in_plate_m
    both = ippe_square_both(pixels_px, camera, side_m, undistort)
    poses = [np.array([s[k % len(s)] for s in both]).reshape(-1, 4, 4) for k in (0, 1)]  # IPPE may give one
    return [dots_from_pose(p, dots)[:, :3, 2] for p in poses]


def weights(g) -> np.ndarray:
    """Eq. 33-34: q = 1/g normalised by Q; frames with g = 0 (exact data) share the weight."""
    g = np.asarray(g, float)
    g_min = g.min()
    q = (g == 0).astype(float) if g_min == 0 else g_min / g
    return q / q.sum()


def weighted_mean(values, g) -> np.ndarray:
    """Eq. 34 over the first axis (frames of one pose)."""
    return np.tensordot(weights(g), np.asarray(values, float), axes=1)
