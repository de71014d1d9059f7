"""The engine on a real rig (issue 13's must-show): jin2023_eyetobase from ../shared/real, read by
benchmarks/real_data.py; skipped, saying why, where that folder is absent."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from spotcal.calibrate.closed_forms import HAND_EYE, ROBOT_WORLD
from spotcal.calibrate.point_pipeline import calibrate_points
from spotcal.calibrate.validation import headline

_spec = importlib.util.spec_from_file_location("real_data", Path(__file__).parents[2] / "benchmarks" / "real_data.py")
real_data = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(real_data)
JIN = real_data.REAL / "jin2023_eyetobase"


@pytest.mark.skipif(not JIN.is_dir(), reason=f"{JIN} is absent (public real data, kept outside the repository)")
def test_jin2023_predicts_held_out_poses_as_well_as_the_best_of_nine_estimators():
    """Issue 13: leave-one-pose-out ≤ 0.91 px median, ≤ 2.26 px p95, where OpenCV's closed forms
    reach 1.24–1.88 px; the bad-pose test takes out the one pose whose reading is off."""
    data, camera = real_data.jin2023(JIN)
    result = calibrate_points("jin2023_eyetobase", data, camera, bootstrap_samples=10)
    found = headline(result.validation)
    assert found["loo_px_median"] <= 0.91 and found["loo_px_p95"] <= 2.26, found
    closed = [headline(result.held_out[name])["loo_px_median"] for name in (*HAND_EYE, *ROBOT_WORLD)]
    assert 1.2 < min(closed) and max(closed) < 2.0
    assert [r["pose"] for r in result.rejected] == [13] and found["poses"] == 50
    assert result.recommended.sensor.name == "camera_in_base" and result.depth_scale == pytest.approx(
        1 / 1.0015, abs=3e-4
    )
    sigma = np.r_[result.covariance.diagonal()[:6]] ** 0.5
    assert np.all(sigma[3:] < 2e-3)  # the 1σ of the camera position under 2 mm
