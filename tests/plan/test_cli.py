"""`spotcal plan` on small simulated sessions (issue 8)."""

import json
import shutil

import numpy as np
import pandas as pd
import pytest
import yaml

from spotcal.cli import main
from spotcal.core.lab import LAB_CAMERA_IN_BASE
from spotcal.core.robot import load_robot, urdf_path
from spotcal.core.transforms import Transform
from spotcal.problems import EXIT_BAD_INPUT
from spotcal.session.load import load_session


@pytest.fixture(scope="module")
def small_lab(make_session):
    return make_session("lab", 1, poses=3, frames=2)


def test_plan_proposes_reachable_poses_and_writes_table_plot_and_manifest(small_lab, tmp_path, capsys):
    results = tmp_path / "lab"
    code = main(
        [
            "plan",
            str(small_lab),
            "--results-dir",
            str(results.parent),
            "--count",
            "3",
            "--candidates",
            "12",
            "--target-mm",
            "0.05",
            "--target-deg",
            "0.001",
        ]
    )
    assert code == 0
    table = pd.read_csv(results / "plan.csv")
    assert list(table["source"]) == ["session"] * 3 + ["plan"] * 3
    assert list(table["poses"]) == [1, 2, 3, 4, 5, 6] and list(table["pose"]) == [0, 1, 2, 3, 4, 5]
    robot = load_robot(str(urdf_path("irp6p")))
    for _, row in table[table["source"] == "plan"].iterrows():
        q = row[[f"q{j}" for j in range(1, 7)]].to_numpy(float)
        assert robot.within_limits(q)
        pose = Transform.from_xyz_quat(
            row[["x", "y", "z"]].to_numpy(float), row[["qx", "qy", "qz", "qw"]].to_numpy(float), "effector", "base"
        )
        assert np.allclose(robot.effector_in_base(q).matrix, pose.matrix, atol=1e-8)
    sigma = table["sigma_tx_mm"].to_numpy()
    assert np.all(np.diff(sigma) <= 0)  # every planned pose helps
    assert (table["enough"] == 0).all()  # a 0.05 mm target is out of reach of six poses
    assert "not met yet" in capsys.readouterr().out
    manifest = json.loads((results / "plan_figures.json").read_text())
    assert [m["file"] for m in manifest] == ["plots/plan_convergence.png"]
    assert (results / manifest[0]["file"]).stat().st_size > 0


def test_plan_without_count_stops_when_the_target_is_met(small_lab, tmp_path, capsys):
    results = tmp_path / "lab"
    main(
        [
            "plan",
            str(small_lab),
            "--results-dir",
            str(results.parent),
            "--candidates",
            "12",
            "--target-mm",
            "2",
            "--target-deg",
            "0.2",
        ]
    )
    table = pd.read_csv(results / "plan.csv")
    enough = table.index[table["enough"] == 1]
    assert len(table) == 6 and list(enough) == [5]  # met from the calibrate stage's minimum of six poses on
    assert "enough: the target is met after 6 poses" in capsys.readouterr().out


def test_plan_uses_the_calibration_result_and_refuses_a_broken_one(small_lab, tmp_path, capsys):
    results = tmp_path / "lab"
    results.mkdir()
    camera_in_base = LAB_CAMERA_IN_BASE.matrix
    camera_in_base[:3, 3] += [0.01, -0.01, 0.02]
    noise = {"pixel_px": 0.2, "floor_px": 0.05, "robot_translation_m": 1e-4, "robot_rotation_rad": 2e-4}
    (results / "calibration.json").write_text(
        json.dumps({"camera_in_base": camera_in_base.tolist(), "uncertainty": {"noise_model": noise}})
    )
    assert (
        main(["plan", str(small_lab), "--results-dir", str(results.parent), "--count", "1", "--candidates", "4"]) == 0
    )
    said = capsys.readouterr().out
    assert "camera_in_base from lab/calibration.json" in said and "calibration.json noise_model" in said
    (results / "calibration.json").write_text("{not json")
    with pytest.raises(SystemExit) as stop:
        main(["plan", str(small_lab), "--results-dir", str(results.parent), "--count", "1", "--candidates", "4"])
    assert stop.value.code == EXIT_BAD_INPUT
    problems = pd.read_csv(results / "problems.csv")
    assert problems["file"].str.endswith("calibration.json").any() and problems["stage"].eq("plan").all()
    assert "calibration.json" in capsys.readouterr().err


def test_plan_takes_the_detection_noise_from_the_frames_scatter(small_lab, tmp_path):
    from spotcal.plan.next_poses import plan_session
    from spotcal.plan.planner import Target

    rng = np.random.default_rng(2)
    frames = pd.DataFrame({"frame": range(6), "pose": [0, 0, 1, 1, 2, 2], "status": "ok"})
    for name in [f"{a}{k}" for k in range(1, 5) for a in "uv"] + ["uc", "vc"]:
        frames[name] = 300 + np.repeat(rng.uniform(-50, 50, 3), 2) + rng.normal(0, 0.3, 6)
    frames.to_csv(tmp_path / "frames.csv", index=False)
    plan = plan_session(
        load_session(small_lab), tmp_path / "calibration.json", tmp_path / "frames.csv", 1, Target(), candidates=4
    )
    # named as the report shows it: session folder and file, no folder of the machine
    assert plan.sources["noise"].startswith(f"detection frame scatter in {tmp_path.name}/frames.csv")
    assert str(tmp_path.parent) not in str(plan.sources)
    assert 0.1 < plan.noise.pixel_px < 0.6 and plan.noise.robot_translation_m == pytest.approx(2e-4)


def real_rig(small_lab, folder, drop=("robot", "simulation", "camera")):
    """The small lab as a real rig's session: poses as effector_in_base (no joint angles, so no
    URDF needed to load it), no simulation record, and without the keys ``drop``."""
    session = load_session(small_lab)
    shutil.copytree(small_lab / "frames", folder / "frames")
    doc = yaml.safe_load((small_lab / "session.yaml").read_text())
    (folder / "session.yaml").write_text(yaml.safe_dump({k: v for k, v in doc.items() if k not in drop}))
    poses = session.frames[["frame", "pose", "file"]].copy()
    for column, values in zip(
        ["x", "y", "z", "qx", "qy", "qz", "qw"],
        np.array([[*e.translation_m, *e.quat_xyzw] for e in session.effector_in_base]).T,
    ):
        poses[column] = values
    poses.to_csv(folder / "poses.csv", index=False)
    return doc


def plan(folder, tmp_path, *extra):
    return main(
        ["plan", str(folder), "--results-dir", str(tmp_path / "results"), "--count", "1", "--candidates", "4", *extra]
    )


def refused(folder, tmp_path, capsys, *extra) -> str:
    with pytest.raises(SystemExit) as stop:
        plan(folder, tmp_path, *extra)
    assert stop.value.code == EXIT_BAD_INPUT
    return capsys.readouterr().err


def test_plan_refuses_to_guess_the_robot(small_lab, tmp_path, capsys):
    folder = tmp_path / "rig"
    real_rig(small_lab, folder, drop=("robot", "simulation"))
    said = refused(folder, tmp_path, capsys)
    assert "robot: planning needs the arm's URDF" in said and "--robot irp6p" in said
    said = refused(folder, tmp_path, capsys, "--robot", str(tmp_path / "nowhere.urdf"))
    assert "nowhere.urdf not found" in said


def test_plan_refuses_to_guess_the_camera_intrinsics(small_lab, tmp_path, capsys):
    folder = tmp_path / "rig"
    doc = real_rig(small_lab, folder)
    said = refused(folder, tmp_path, capsys, "--robot", "irp6p")
    assert "camera: planning needs the camera's intrinsics" in said and "--camera FILE" in said
    (tmp_path / "camera.yaml").write_text(yaml.safe_dump({"camera": {k: doc["camera"][k] for k in ("fx", "fy")}}))
    said = refused(folder, tmp_path, capsys, "--robot", "irp6p", "--camera", str(tmp_path / "camera.yaml"))
    assert "camera: missing width, height, cx, cy, dist" in said


def test_plan_refuses_to_guess_the_camera_pose_then_plans_from_a_rough_one(small_lab, tmp_path, capsys):
    folder = tmp_path / "rig"
    doc = real_rig(small_lab, folder)
    camera = tmp_path / "camera.yaml"
    camera.write_text(yaml.safe_dump({"camera": doc["camera"]}))
    said = refused(folder, tmp_path, capsys, "--robot", "irp6p", "--camera", str(camera))
    assert "no camera_in_base to plan around" in said and "spotcal calibrate" in said
    rough = LAB_CAMERA_IN_BASE.matrix
    rough[:3, 3] += [0.05, -0.03, 0.02]
    camera.write_text(yaml.safe_dump({"camera": doc["camera"], "in_base": rough.tolist()}))
    assert plan(folder, tmp_path, "--robot", "irp6p", "--camera", str(camera)) == 0
    assert f"camera_in_base from prior: in_base of {camera}" in capsys.readouterr().out
