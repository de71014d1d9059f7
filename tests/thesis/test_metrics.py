"""The thesis's error analysis (§5.2): eq. 35, Table 1, Fig. 23 conventions, Table 2."""

import numpy as np
import pandas as pd
import pytest
from scipy.spatial.transform import Rotation

from spotcal.core.transforms import Transform
from spotcal.thesis import metrics

# The lab camera implied by thesis Table 2: G_x ≈ 0.77 + C_y, G_y ≈ C_x, G_z ≈ 1.19 − C_z.
LOOK_DOWN = np.array([[0, 1, 0], [1, 0, 0], [0, 0, -1.0]])
CAMERA_IN_BASE = Transform.from_rotation_translation(LOOK_DOWN, [0.77, 0.0, 1.19], "camera", "base")


def test_eq35_error_vector_is_mapped_camera_point_minus_base_point():
    c_p = np.array([[0.221, 0.233, 1.171], [-0.269, 0.194, 1.091]])
    g_p = CAMERA_IN_BASE.apply(c_p) + [[0.01, 0, 0], [0, -0.02, 0]]
    assert np.allclose(metrics.error_vectors(CAMERA_IN_BASE, c_p, g_p), [[-0.01, 0, 0], [0, 0.02, 0]])
    with pytest.raises(ValueError, match="camera_in_base"):
        metrics.error_vectors(CAMERA_IN_BASE.inverse(), c_p, g_p)


def test_table1_err_curr_uses_the_step_poses_and_err_tot_all():
    rng = np.random.default_rng(0)
    c_p = rng.uniform(-0.2, 0.2, (6, 3)) + [0, 0, 1.0]
    offsets = np.array([0.01, 0.01, 0.01, 0.01, 0.03, 0.05])
    g_p = CAMERA_IN_BASE.apply(c_p) + np.c_[offsets, np.zeros((6, 2))]
    table = metrics.incremental_table([CAMERA_IN_BASE] * 3, c_p, g_p)
    assert table["step"].tolist() == [1, 2, 3] and table["poses"].tolist() == [4, 5, 6]  # Table 1: step 1 has 4 pairs
    assert np.allclose(table["err_curr_m"], [0.01, 0.014, offsets.mean()])
    assert np.allclose(table["err_tot_m"], offsets.mean())
    assert table.columns.tolist() == metrics.INCREMENTAL_COLUMNS


def test_euler_conventions():
    phi, theta, psi, roll, pitch, yaw = np.radians([30, 40, 50, 10, -20, 70])
    zyz = Rotation.from_matrix(
        Rotation.from_euler("z", phi).as_matrix()
        @ Rotation.from_euler("y", theta).as_matrix()
        @ Rotation.from_euler("z", psi).as_matrix()
    )
    assert np.allclose(
        metrics.euler_zyz_deg(Transform.from_rotation_translation(zyz.as_matrix(), [0, 0, 0], "camera", "base")),
        [30, 40, 50],
    )
    rz, ry, rx = (Rotation.from_euler(a, v).as_matrix() for a, v in (("z", yaw), ("y", pitch), ("x", roll)))
    pose = Transform.from_rotation_translation(rz @ ry @ rx, [0, 0, 0], "camera", "base")
    assert np.allclose(metrics.rpy_deg(pose), [10, -20, 70])


def test_fig23_drift_is_absolute_and_wraps_angles():
    table = pd.DataFrame(
        {
            "step": [1, 2],
            "poses": [4, 5],
            "tx_m": [0.5, 0.49],
            "ty_m": [0, 0],
            "tz_m": [1, 1.01],
            "phi_deg": [179.0, -179.0],
            "theta_deg": [170, 171],
            "psi_deg": [0, 0],
            "roll_deg": [-179.5, 179.5],
            "pitch_deg": [0, 0],
            "yaw_deg": [90, 87],
        }
    )
    d = metrics.drift(table)
    assert np.allclose(
        d.iloc[1][["tx_m", "tz_m", "phi_deg", "theta_deg", "roll_deg", "yaw_deg"]], [0.01, 0.01, 2, 1, 1, 3]
    )
    assert np.allclose(d.iloc[0][metrics.ZYZ + metrics.RPY + metrics.TRANSLATION], 0)


def test_fig25_error_against_camera_coordinates():
    c_p = np.array([[0.1, 0.0, 1.0], [0.0, 0.1, 0.9]])
    g_p = CAMERA_IN_BASE.apply(c_p) - [[0, 0, 0.003], [0.004, 0, 0]]
    table = metrics.error_vs_position(CAMERA_IN_BASE, [3, 7], c_p, g_p)
    assert table["pose"].tolist() == [3, 7]
    assert np.allclose(table["dp_m"], [0.003, 0.004]) and np.allclose(table["cz_m"], [1.0, 0.9])


def test_table2_sign_is_measured_minus_computed():
    """Thesis Table 2, row 1: δp = G_p measured − G_p computed = (−0.006, −0.008, 0.006), Δp 0.013."""
    computed = np.array([1.0053, 0.2519, 0.0136])
    c_p = CAMERA_IN_BASE.inverse().apply(computed)
    table = metrics.dot_search_table(CAMERA_IN_BASE, [0], c_p, [[0.999, 0.243, 0.020]])
    assert np.allclose(table[["dx_m", "dy_m", "dz_m"]].iloc[0], [-0.0063, -0.0089, 0.0064], atol=1e-9)
    assert table["dp_m"].iloc[0] == pytest.approx(0.013, abs=0.001)
