"""`spotcal plan` on a session of a board (issue 27): a rendered ChArUco eye-in-hand twin session,
the real kuka2 session as `spotcal import` makes it, and the refusal where there is no arm to plan for."""

import numpy as np
import pandas as pd
import pytest
from scipy.spatial import ConvexHull

from fixtures.boards import CAMERA, write_board_session
from fixtures.real import kuka2_import_arguments, real_dataset
from fixtures.stages import calibrate_session
from spotcal.cli import main
from spotcal.core.io import read_json
from spotcal.problems import EXIT_BAD_INPUT


@pytest.mark.slow
def test_plan_on_a_charuco_eye_in_hand_session(make_session, tmp_path, capsys):
    folder = make_session("charuco", 1, poses=8, frames=1, setup="eye_in_hand")
    out = tmp_path / "results" / folder.name
    calibrate_session(folder, out, bootstrap=5)
    assert main(["plan", str(folder), "--results-dir", str(tmp_path / "results"), "--count", "3"]) == 0
    said = capsys.readouterr().out
    assert "camera_in_effector" in said and "URDF joint limits" in said
    table = pd.read_csv(out / "plan.csv")
    assert list(table["source"]) == ["session"] * 8 + ["plan"] * 3
    assert table.loc[table["source"] == "plan", "q1"].notna().all()
    assert (table["sigma_tx_mm"].diff().dropna() <= 1e-9).all()
    assert (out / "plots" / "plan_convergence.png").is_file()
    assert read_json(out / "plan_figures.json")


def test_plan_refuses_a_board_session_without_an_arm_to_plan_for(tmp_path, capsys):
    folder = tmp_path / "rig"
    write_board_session(folder, "chessboard", camera=CAMERA, frames=3)
    poses = pd.read_csv(folder / "poses.csv")
    poses[["frame", "pose", "file"]].assign(q1=0.1, q2=0.2).to_csv(folder / "poses.csv", index=False)
    with pytest.raises(SystemExit) as stop:
        main(["plan", str(folder), "--results-dir", str(tmp_path / "results")])
    assert stop.value.code == EXIT_BAD_INPUT
    assert "robot: {urdf: ...}" in capsys.readouterr().err


def test_plan_refuses_a_session_with_neither_joint_angles_nor_cartesian_readings(tmp_path, capsys):
    folder = tmp_path / "rig"
    write_board_session(folder, "chessboard", camera=CAMERA, frames=3)
    pd.read_csv(folder / "poses.csv")[["frame", "pose", "file"]].to_csv(folder / "poses.csv", index=False)
    with pytest.raises(SystemExit) as stop:
        main(["plan", str(folder), "--results-dir", str(tmp_path / "results")])
    assert stop.value.code == EXIT_BAD_INPUT
    said = capsys.readouterr().err
    assert "poses.csv" in said and "x,y,z,qx,qy,qz,qw" in said and "q1..qN" in said


KUKA2 = real_dataset("kuka2_eyeinhand")


@pytest.mark.skipif(KUKA2 is None, reason="../shared/real/kuka2_eyeinhand is absent (real data, not in the repo)")
@pytest.mark.slow
def test_plan_on_the_kuka2_session_gives_cartesian_poses_in_its_controllers_format(tmp_path, capsys):
    """Issue 27's must-show: Cartesian readings only (a 4x4 a line, metres), so the planned poses stay
    within the recorded positions' hull plus its margin and are written as the pose file writes them."""
    folder, results = tmp_path / "raw" / "kuka2", tmp_path / "results"
    assert main(["import", str(folder), *kuka2_import_arguments(KUKA2, tmp_path)]) == 0
    calibrate_session(folder, results / "kuka2", bootstrap=5)
    assert main(["plan", str(folder), "--results-dir", str(results), "--count", "4"]) == 0
    out = capsys.readouterr().out
    assert "camera_in_effector" in out and "arm model: affine" in out  # the model kuka2's calibration chose
    table = pd.read_csv(results / "kuka2" / "plan.csv")
    planned = table[table["source"] == "plan"]
    assert len(planned) == 4 and (results / "kuka2" / "plots" / "plan_convergence.png").is_file()
    hull = ConvexHull(table.loc[table["source"] == "session", ["x", "y", "z"]].to_numpy())
    outside_m = (planned[["x", "y", "z"]].to_numpy() @ hull.equations[:, :3].T + hull.equations[:, 3]).max(axis=1)
    assert (outside_m <= 0.05 + 1e-9).all()
    np.testing.assert_allclose(
        planned[["controller_x_m", "controller_y_m", "controller_z_m"]], planned[["x", "y", "z"]]
    )
    assert {f"controller_m{r}{c}" for r in range(3) for c in range(3)} <= set(table.columns)
