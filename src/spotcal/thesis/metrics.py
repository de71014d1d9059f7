"""The thesis's error analysis of a calibration (§5.1–5.2).

* δp = camera_in_base · C_p − G_p (eq. 35), Δp = ‖δp‖: C_p a plate centre localised in the camera
  frame (§3.2), G_p the same centre from the robot (effector_in_base · plate_in_effector);
* err_curr(j), err_tot(j) (Table 1, Fig. 24): mean Δp with the step-j matrix over the pairs known at
  step j, and over all N pairs;
* Euler angles and their drift |i − i0| against the pose number (Fig. 23). Convention: ZYZ
  (φ, θ, ψ), intrinsic, as in the thesis's robotics texts; also roll-pitch-yaw = rotations about the
  fixed x, y, z axes (R = Rz(yaw) Ry(pitch) Rx(roll)). Angle drifts are wrapped to [0°, 180°];
* Δp against C_x, C_y, C_z (Fig. 25); the dot-search validation (Table 2).
"""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd

from ..core.transforms import Transform

ZYZ = ["phi_deg", "theta_deg", "psi_deg"]
RPY = ["roll_deg", "pitch_deg", "yaw_deg"]
TRANSLATION = ["tx_m", "ty_m", "tz_m"]
INCREMENTAL_COLUMNS = ["step", "poses", "err_curr_m", "err_tot_m", *TRANSLATION, *ZYZ, *RPY]


def error_vectors(camera_in_base: Transform, centre_in_camera_m, centre_in_base_m) -> np.ndarray:
    """δp (eq. 35), (N, 3) metres; NaN rows where a centre was not localised."""
    if (camera_in_base.child, camera_in_base.parent) != ("camera", "base"):
        raise ValueError(f"eq. 35 needs camera_in_base, got {camera_in_base.name}")
    return camera_in_base.apply(centre_in_camera_m) - np.atleast_2d(centre_in_base_m)


def mean_error_m(camera_in_base: Transform, centre_in_camera_m, centre_in_base_m) -> float:
    """Mean Δp over the given pairs (poses without a localised centre are left out)."""
    return float(
        np.nanmean(np.linalg.norm(error_vectors(camera_in_base, centre_in_camera_m, centre_in_base_m), axis=1))
    )


def euler_zyz_deg(transform: Transform) -> np.ndarray:
    """(φ, θ, ψ); at θ = 0° or 180° (a camera looking straight down) only φ ± ψ is defined and ψ is 0."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        return transform.euler_deg("ZYZ")


def rpy_deg(transform: Transform) -> np.ndarray:
    return transform.euler_deg("xyz")


def incremental_table(
    steps: list[Transform], centre_in_camera_m, centre_in_base_m, first_poses: int = 4
) -> pd.DataFrame:
    """Table 1 plus the Fig. 23 parameters: step j uses the first ``first_poses + j − 1`` poses."""
    rows = []
    for j, camera_in_base in enumerate(steps, start=1):
        k = first_poses + j - 1
        rows.append(
            [
                j,
                k,
                mean_error_m(camera_in_base, centre_in_camera_m[:k], centre_in_base_m[:k]),
                mean_error_m(camera_in_base, centre_in_camera_m, centre_in_base_m),
                *camera_in_base.translation_m,
                *euler_zyz_deg(camera_in_base),
                *rpy_deg(camera_in_base),
            ]
        )
    table = pd.DataFrame(rows, columns=INCREMENTAL_COLUMNS)
    return table.astype({"step": int, "poses": int})


def drift(table: pd.DataFrame) -> pd.DataFrame:
    """|i − i0| of every parameter against the first step (Fig. 23); angles wrapped."""
    out = table[["step", "poses"]].copy()
    out[TRANSLATION] = (table[TRANSLATION] - table[TRANSLATION].iloc[0]).abs()
    angles = ZYZ + RPY
    out[angles] = ((table[angles] - table[angles].iloc[0] + 180.0) % 360.0 - 180.0).abs()
    return out


def error_vs_position(camera_in_base: Transform, poses, centre_in_camera_m, centre_in_base_m) -> pd.DataFrame:
    """Δp^(N) of every pose against its localised position C_x, C_y, C_z (Fig. 25)."""
    delta = error_vectors(camera_in_base, centre_in_camera_m, centre_in_base_m)
    table = pd.DataFrame(np.asarray(centre_in_camera_m, float), columns=["cx_m", "cy_m", "cz_m"])
    table.insert(0, "pose", np.asarray(poses, int))
    table[["dx_m", "dy_m", "dz_m"]] = delta
    table["dp_m"] = np.linalg.norm(delta, axis=1)
    return table


def dot_search_table(camera_in_base: Transform, poses, point_in_camera_m, measured_in_base_m) -> pd.DataFrame:
    """Table 2: localised points mapped to base, against the same points measured in base.

    The thesis writes δp_i = G_p_measured − G_p_computed (§5.2.2), the sign used here.
    """
    c_p = np.atleast_2d(np.asarray(point_in_camera_m, float))
    g_measured = np.atleast_2d(np.asarray(measured_in_base_m, float))
    g_computed = camera_in_base.apply(c_p)
    table = pd.DataFrame({"pose": np.asarray(poses, int)})
    for name, values in (
        ("c", c_p),
        ("g_measured", g_measured),
        ("g_computed", g_computed),
        ("d", g_measured - g_computed),
    ):
        for axis, column in zip("xyz", values.T):
            table[f"{name}{axis}_m"] = column
    table["dp_m"] = np.linalg.norm(g_measured - g_computed, axis=1)
    return table
