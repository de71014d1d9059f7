"""calibrate_figures.json (`spotcal.calibrate.figures`): the arm's error over the poses is drawn, with
its table, where the chosen arm model moves the readings, and not where the plain model is kept."""

import json

import pandas as pd
import pytest

from spotcal.calibrate.figures import ARM_COLUMNS, ARM_FIGURE, write_point_figures

HELD_OUT = {"loo_px_median": 0.8, "loo_px_p95": 1.6, "loo_mm_median": 0.3, "loo_mm_p95": 0.6}


def calibration(name: str) -> dict:
    per_pose = [
        {"pose": p, "points": 4, "px_median": 0.8, "px_max": 1.2, "mm_median": 0.3, "mm_max": 0.5} for p in range(3)
    ]
    shift = 0.0 if name == "plain" else 1.5
    changes = [
        {"pose": p, "dx_mm": shift, "dy_mm": -shift, "dz_mm": 0.0, "shift_mm": 1.4 * shift, "turn_deg": 0.0,
         "loo_px_with": 0.8, "loo_px_without": 1.0}
        for p in range(3)
    ]  # fmt: skip
    return {
        "method": "reprojection_ls",
        "method_choice": {"rule": "the plain fit unless", "paired_t": 2.5},
        "methods": {"reprojection_ls": {"validation": HELD_OUT}},
        "validation": {
            **HELD_OUT,
            "poses": 3,
            "points": 12,
            "mm": "lateral",
            "refit": "refitted",
            "per_pose": per_pose,
        },
        "arm_model": {
            "name": name,
            "what": "a model",
            "rule": "the simplest unless",
            "meaning": f"Your arm's positions are off by up to {2.1 * shift:.2g} mm.",
            "models": {"plain": {}, "affine": {"against": "plain", "paired_t": 3.0 if name == "affine" else 0.1}},
            "per_pose": changes,
        },
    }


@pytest.mark.parametrize("name", ["affine", "plain"])
def test_the_arms_figure_is_drawn_only_where_its_model_moves_the_readings(tmp_path, name):
    write_point_figures(calibration(name), tmp_path / "calibrate_figures.json")
    entries = {e["file"]: e for e in json.loads((tmp_path / "calibrate_figures.json").read_text())}
    assert (ARM_FIGURE in entries) == (name == "affine")
    if name == "affine":
        assert entries[ARM_FIGURE]["caption"].startswith("Your arm's positions are off by up to 3.2 mm.")
        table = pd.read_csv(tmp_path / "tables" / "arm_correction_per_pose.csv")
        assert list(table.columns) == ARM_COLUMNS and (tmp_path / ARM_FIGURE).is_file()
