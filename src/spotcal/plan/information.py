"""The planner's view of the calibration's information model (`spotcal.calibrate.uncertainty`):
noise levels, the prior, and predicted 1σ."""

from __future__ import annotations

import numpy as np

from ..calibrate.uncertainty import camera_covariance, sigma_components
from ..calibrate.weighting import NoiseModel
from ..core.lab import REPEATABILITY_DEG, REPEATABILITY_M

# A non-informative prior (1 rad, 1 m) only keeps the matrix invertible before the 3rd pose.
PRIOR_SIGMA = 1.0


def simulator_noise(
    pixel_px: float,
    floor_px: float,
    repeatability_m: float = REPEATABILITY_M,
    repeatability_deg: float = REPEATABILITY_DEG,
) -> NoiseModel:
    """Detection levels as given, the robot's reading error as the simulator's repeatability (the
    simulated lab's by default)."""
    return NoiseModel(pixel_px, floor_px, repeatability_m, float(np.radians(repeatability_deg)))


def prior_information(size: int) -> np.ndarray:
    return np.eye(size) / PRIOR_SIGMA**2


def predicted_sigma(information) -> dict:
    """1σ of camera_in_base: ``rotation_deg`` (3) and ``translation_mm`` (3), base axes."""
    return sigma_components(camera_covariance(information))
