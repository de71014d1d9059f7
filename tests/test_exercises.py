"""Lab exercises: each model answer passes its notebook's check; typical wrong answers do not."""

import json
import os
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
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


@pytest.mark.slow  # starts a JupyterLab server, seconds: CI runs it
def test_jupyterlab_of_this_venv_opens_the_exercises_as_notebooks(tmp_path):
    """`make exercises`: the venv's JupyterLab defaults .py files to the Jupytext notebook viewer
    (notebooks/exercises/jupyterlab-overrides.json, installed by the Makefile) and serves them as notebooks."""
    lab = Path(sys.executable).with_name("jupyter")
    settings = Path(sys.prefix) / "share" / "jupyter" / "lab" / "settings" / "overrides.json"
    assert json.loads(settings.read_text()) == json.loads((EXERCISES / "jupyterlab-overrides.json").read_text())
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    server = subprocess.Popen(
        [
            str(lab),
            "lab",
            "--allow-root",
            "--no-browser",
            f"--port={port}",
            "--ServerApp.token=",
            "--ServerApp.password=",
            f"--ServerApp.root_dir={EXERCISES}",
            f"--ServerApp.runtime_dir={tmp_path}",
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env={**os.environ, "HOME": str(tmp_path)},
    )
    base = f"http://127.0.0.1:{port}"
    try:
        for _ in range(120):
            try:
                urllib.request.urlopen(f"{base}/api/status", timeout=1)
                break
            except OSError:
                time.sleep(0.5)
        plugin = json.load(urllib.request.urlopen(f"{base}/lab/api/settings/@jupyterlab/docmanager-extension:plugin"))
        assert plugin["schema"]["properties"]["defaultViewers"]["default"] == {"python": "Jupytext Notebook"}
        served = json.load(urllib.request.urlopen(f"{base}/api/contents/01_hsv_thresholds.py?type=notebook&content=1"))
        assert served["type"] == "notebook" and any(c["cell_type"] == "code" for c in served["content"]["cells"])
    finally:
        server.terminate()
        server.wait(timeout=30)
        shutil.rmtree(tmp_path / ".jupyter", ignore_errors=True)
