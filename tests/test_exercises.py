"""Lab exercises: each model answer passes its notebook's check; typical wrong answers do not."""

import sys
from pathlib import Path

import nbformat
import numpy as np
import pytest

from spotcal.report.render import execute_notebook
from spotcal.session.model import Detection

EXERCISES = Path(__file__).resolve().parents[1] / "notebooks" / "exercises"
sys.path.insert(0, str(EXERCISES))

import checks  # noqa: E402
from solutions import pnp  # noqa: E402


def verdicts(executed) -> list[str]:
    """The text of every check verdict the notebook printed."""
    cells = nbformat.read(str(executed), as_version=4).cells
    texts = [o.get("data", {}).get("text/plain", "") for c in cells if c.cell_type == "code" for o in c.outputs]
    return [t for t in texts if t.startswith(("Correct!", "Not yet:"))]


@pytest.mark.parametrize("notebook", sorted(p.name for p in EXERCISES.glob("[0-9][0-9]_*.py")))
def test_model_answer_passes_the_check_cell(notebook, tmp_path):
    executed = tmp_path / "out.ipynb"
    execute_notebook(EXERCISES / notebook, executed, {"solution": True}, cwd=EXERCISES)
    found = verdicts(executed)
    assert found and all(v.startswith("Correct!") for v in found), found


def clockwise(red_px, greens_px):
    """eq. 6 read with v upwards: numbers the dots the wrong way round."""
    offset = np.vstack([red_px, greens_px]) - np.vstack([red_px, greens_px]).mean(axis=0)
    theta = np.arctan2(offset[:, 1], offset[:, 0])
    return np.argsort(np.mod(theta[1:] - theta[0], 2 * np.pi))


def inverted(dots_px, camera, plate):
    """The classic hand-eye confusion: camera_in_plate labelled as plate_in_camera."""
    from spotcal.core.transforms import Transform

    return Transform.from_matrix(pnp.plate_in_camera(dots_px, camera, plate).inverse().matrix, "plate", "camera")


def ignores_distortion(dots_px, camera, plate):
    import cv2

    from spotcal.core.transforms import Transform

    ok, rvec, tvec = cv2.solvePnP(plate.dots_in_plate_m, dots_px, camera.matrix, None, flags=cv2.SOLVEPNP_IPPE)
    return Transform.from_rvec_tvec(rvec, tvec, "plate", "camera")


@pytest.mark.parametrize(
    "check, wrong",
    [
        (checks.check_thresholds, Detection()),  # the thesis's Table 3 boxes under the dim light
        (checks.check_numbering, lambda red, greens: np.arange(3)),
        (checks.check_numbering, clockwise),
        (checks.check_weighted_average, lambda xyz, g: (np.mean(xyz, axis=0), np.max(g))),
        (
            checks.check_weighted_average,
            lambda xyz, g: (np.average(xyz, axis=0, weights=1 / np.asarray(g)), np.mean(g)),
        ),
        (checks.check_plate_pose, inverted),
        (checks.check_plate_pose, ignores_distortion),
        (checks.check_numbering, lambda red, greens: 1 / 0),  # a crash is a verdict, not a traceback
    ],
    ids=["table3-boxes", "unsorted", "clockwise", "plain-mean", "mean-g", "inverted", "no-distortion", "crash"],
)
def test_wrong_answers_fail_the_check(check, wrong):
    verdict = check(wrong)
    assert not verdict.passed and repr(verdict).startswith("Not yet:"), verdict
