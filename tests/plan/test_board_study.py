"""The board planning study (spotcal.plan.board_study) and the planner on recorded poses
(general.choose_recorded), on synthetic rigs of both setups."""

import numpy as np
import pandas as pd
import pytest

from spotcal.calibrate.synthetic import CAMERA, Views, board_points, random_rig
from spotcal.plan import board_study as B
from spotcal.plan import general as G
from spotcal.plan.information import predicted_sigma, prior_information


@pytest.mark.parametrize("setup", B.SETUPS)
def test_the_planner_on_recorded_poses_predicts_less_than_random_ones(setup):
    rng = np.random.default_rng(3)
    points = board_points(9, 6, 0.025)
    rig = random_rig(setup, rng, 60, CAMERA, points, 0.8, Views(**B.VIEWS))
    scene = B.pool_scene(rig, "chessboard", rig.sensor, rig.mount)
    chosen = G.choose_recorded(scene, rig.effector_in_base, 8, 1, B.NOISE, True)
    assert len(set(chosen)) == 8
    offer = G.information(scene, rig.effector_in_base, 1, B.NOISE, True)

    def spread_mm(index):
        return np.linalg.norm(predicted_sigma(prior_information(12) + offer[index].sum(axis=0))["translation_mm"])

    randoms = [spread_mm(rng.choice(60, 8, replace=False)) for _ in range(50)]
    assert spread_mm(chosen) < min(randoms)


def test_a_charuco_pool_has_partial_views_with_enough_corners():
    rows = B.run(0, "charuco", "eye_to_hand", B.BoardStudy(counts=(8,), pool=40))
    assert {r["strategy"] for r in rows} == {"planner", "random"}
    rng = np.random.default_rng(0)
    points = B.TARGETS["charuco"]
    views = Views(needed=G.needed_points("charuco", len(points)), **B.VIEWS)
    rig = random_rig("eye_to_hand", rng, 40, CAMERA, points, B.DISTANCE_M, views)
    seen = G.in_view(B.pool_scene(rig, "charuco", rig.sensor, rig.mount), rig.effector_in_base).sum(axis=1)
    assert (seen >= 1).all() and (seen < len(points)).any()


@pytest.mark.parametrize("target", list(B.TARGETS))
def test_the_study_fits_within_a_few_predicted_sigma_of_the_truth(target):
    table = pd.DataFrame([row for seed in range(3) for row in B.run(seed, target, "eye_in_hand")])
    predicted = table.groupby(["seed", "strategy"])["predicted_position_mm"]
    assert predicted.apply(lambda s: s.is_monotonic_decreasing).all()
    assert (table["position_mm"] < 5 * table["predicted_position_mm"]).all()
    assert (table["rotation_deg"] < 5 * table["predicted_rotation_deg"]).all()
