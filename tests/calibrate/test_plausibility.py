"""Whether a calibration is believable: each check of `spotcal.calibrate.plausibility` on rigs with
known truth, the clean one silent."""

from dataclasses import replace

import numpy as np
import pandas as pd
import pytest
from scipy.spatial.transform import Rotation
from scipy.stats import chi2

from spotcal.calibrate import plausibility as p
from spotcal.calibrate.closed_forms import view_poses
from spotcal.calibrate.points import chain_of
from spotcal.calibrate.refine import refine
from spotcal.calibrate.synthetic import random_rig, synthetic_point_data
from spotcal.calibrate.weighting import LEVEL_BOUNDS, NoiseModel
from spotcal.core.errors import SessionError
from spotcal.core.lens_fit import Views

SETUPS = ["eye_to_hand", "eye_in_hand"]
ARM = NoiseModel(0.1, 0.02, 2e-4, np.radians(0.02))  # a board detector's 0.1 px, a good arm's repeatability
DERANGEMENT = [3, 7, 0, 5, 1, 6, 2, 4, 9, 8, 11, 10]  # no pose keeps its reading, and no one-pose shift


def rig_data(setup, seed, noise=ARM, poses=12):
    rig = random_rig(setup, np.random.default_rng(seed), poses=poses)
    return rig, synthetic_point_data(rig, noise, np.random.default_rng(seed + 100), frames=3)


def test_positions_farther_than_any_arm_reaches_are_refused_naming_the_row(tmp_path):
    readings = np.tile(np.eye(4), (3, 1, 1))
    readings[:, :3, 3] = [[0.5, 0.2, 0.3], [1.2, -0.4, 0.8], [0.1, 0.1, 0.1]]
    p.check_reach(readings, tmp_path / "poses.csv")
    readings[1, :3, 3] *= 1000
    with pytest.raises(SessionError, match="millimetres") as refused:
        p.check_reach(readings, tmp_path / "poses.csv")
    assert refused.value.row == 2 and refused.value.path == tmp_path / "poses.csv"


def test_levels_at_their_bound_and_robot_errors_beyond_an_arm_are_named():
    assert p.level_warnings(ARM) == []
    at_bound = NoiseModel(0.1, LEVEL_BOUNDS["floor_px"][1], 2e-4, 3e-4)
    (floor,) = p.level_warnings(at_bound)
    assert "pixel floor" in floor and "20 px" in floor
    loose = NoiseModel(0.1, 0.02, 0.008, 3e-4)  # 8 mm: a reading no arm makes
    (robot,) = p.level_warnings(loose)
    assert "8 mm" in robot and "more than an arm errs" in robot
    assert len(p.level_warnings(NoiseModel(0.1, 0.02, *[LEVEL_BOUNDS["robot_translation_m"][1]] * 2))) == 3


@pytest.mark.parametrize("dof", [10, 64, 400, 5000])
def test_the_chi2_factor_is_the_01_percent_quantile(dof):
    assert p.chi2_factor(dof) ** 2 == pytest.approx(chi2.ppf(0.999, dof) / dof, rel=0.01)


@pytest.mark.parametrize("setup", SETUPS)
def test_the_reprojection_bound_holds_for_an_arm_and_not_for_readings_a_centimetre_off(setup):
    for noise, warned in ((ARM, False), (NoiseModel(0.1, 0.02, 0.02, np.radians(1.5)), True)):
        rig, data = rig_data(setup, 3, noise)
        fit = refine(data, rig.camera, rig.sensor, rig.mount, True)
        explained = p.explained_rms_px(data, rig.camera, fit.sensor, fit.mount, noise.pixel_px)
        found = p.reprojection_warnings(fit.rms_px, explained, int(data.seen.sum()) * 2 - 12)
        assert bool(found) == warned, (fit.rms_px, explained)


def test_poses_predicted_farther_than_an_arm_errs_are_named():
    held_out = pd.DataFrame({"pose": np.repeat([0, 1, 2], 4), "error_mm": np.repeat([0.4, 0.7, 12.0], 4)})
    (found,) = p.validation_warnings(held_out)
    assert "1 of 3" in found and "pose 2: 12 mm" in found
    assert p.validation_warnings(held_out[held_out["pose"] < 2]) == []


def mistaken(setup, seed, mistake):
    """(chain as read, views, pose ids, alternatives) of a rig whose readings carry ``mistake``."""
    rig, data = rig_data(setup, seed)
    views = view_poses(data, rig.camera)
    effector = data.effector_in_base
    if mistake == "w_first":  # the file's qx..qw columns hold (w, x, y, z)
        effector = effector.copy()
        effector[:, :3, :3] = Rotation.from_quat(
            np.roll(Rotation.from_matrix(effector[:, :3, :3]).as_quat(), 1, axis=1)
        ).as_matrix()
    elif mistake == "conjugated":
        effector = effector.copy()
        effector[:, :3, :3] = np.swapaxes(effector[:, :3, :3], 1, 2)
    elif mistake == "inverted":
        effector = np.linalg.inv(effector)
    elif mistake == "shuffled":
        effector = effector[DERANGEMENT]
    elif mistake == "shifted":
        effector = np.roll(effector, 1, axis=0)
    chain = chain_of(effector, setup)
    alternatives = {name: chain_of(e, setup) for name, e in p.pose_alternatives(effector).items()}
    return chain, views, data.poses, alternatives


@pytest.mark.parametrize("setup", SETUPS)
@pytest.mark.parametrize("seed", [1, 2, 3])
@pytest.mark.parametrize(
    "mistake, cause",
    [
        (None, None),
        ("w_first", "w-first"),
        ("conjugated", "conjugated"),
        ("inverted", "base_in_effector"),
        ("shuffled", "shuffled"),
        ("shifted", "shifted by one pose"),
    ],
)
@pytest.mark.parametrize("implausible", [False, True], ids=["fit plausible", "fit warned"])
def test_the_readings_against_the_images_name_the_mistake(setup, seed, mistake, cause, implausible):
    """The rotations between poses agree, up to the sensor's rotation, however the sensor sits
    (Park's closed form): readings as meant are silent, even when the fit is not believable for
    another reason, and the mistaken ones name their cause."""
    found = p.reading_warnings(*mistaken(setup, seed, mistake), implausible)
    if cause is None:
        assert found == []
    else:
        assert len(found) == 1 and cause in found[0], found


@pytest.mark.parametrize("setup", SETUPS)
def test_the_rotation_check_does_not_depend_on_the_sensor(setup):
    """Relative motions are conjugate by the sensor pose: the mismatch of exact readings is zero."""
    rig = random_rig(setup, np.random.default_rng(5), poses=8)
    exact = synthetic_point_data(rig, NoiseModel(0.0), np.random.default_rng(6))
    assert p.rotation_mismatch_rad(exact.chain, view_poses(exact, rig.camera)) < 1e-6


def board_views(seed, noise_px=0.05):
    """The views of a twin board rig (12 poses, 24 corners) with ``noise_px`` per coordinate."""
    rig, data = rig_data("eye_to_hand", seed, NoiseModel(noise_px * np.sqrt(3)))
    target = [rig.target_points_m] * len(data)
    return rig.camera, Views(data.poses, data.poses, target, list(data.pixels_px))


@pytest.mark.parametrize("seed", [1, 2, 3])
@pytest.mark.parametrize(
    "change, warned", [({}, False), ({"fx": 1.01}, True), ({"k1": 2.0}, True), ({"k1": 0.0}, True)]
)
def test_a_stated_camera_that_does_not_fit_the_views_is_named(seed, change, warned):
    """fx 1 % off, k1 doubled or left out: each view's own pose fits worse than intrinsics fitted
    to the views, by more than chance and than the detection noise; the right camera is silent."""
    camera, views = board_views(seed)
    dist = (camera.dist[0] * change.get("k1", 1.0), *camera.dist[1:])
    stated = replace(camera, fx=camera.fx * change.get("fx", 1.0), dist=dist)
    found = p.lens_warnings(views, stated, ("k1", "k2", "p1", "p2", "k3"))
    assert bool(found) == warned and all("does not fit the views" in f for f in found)
