"""Greedy next-best-pose choice by predicted covariance, the predicted-1σ curve and the stopping rule.

Each step adds the candidate that most improves the criterion of the camera_in_base covariance
(the 6×6 block of the inverse total information, plate_in_effector marginalised when estimated):

* ``a`` (default): A-optimal in target units, Σ_k σ_k² / target_k² over the three rotation and
  three translation components: what the stopping rule looks at;
* ``d``: D-optimal, log det of the covariance (unit-free, the volume of the error ellipsoid).

Greedy selection is the standard approximation to the combinatorial optimal design; D-optimality
is submodular, so greedy is within (1 − 1/e) of the best set for that criterion.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..calibrate.robust import MIN_KEPT
from ..calibrate.uncertainty import camera_covariance
from .information import predicted_sigma

CRITERIA = ("a", "d")
MIN_CALIBRATION_POSES = MIN_KEPT  # below it the calibration cannot drop a bad pose, so no rule says enough
SIGMA_COLUMNS = ["rx_deg", "ry_deg", "rz_deg", "tx_mm", "ty_mm", "tz_mm"]


@dataclass(frozen=True)
class Target:
    """Enough poses when every translation 1σ ≤ ``translation_mm`` and every rotation 1σ ≤ ``rotation_deg``."""

    translation_mm: float = 1.0
    rotation_deg: float = 0.1

    def weights(self) -> np.ndarray:
        """Per local parameter (rad, m): 1 / target² in those units."""
        scale = np.array([np.radians(self.rotation_deg)] * 3 + [self.translation_mm * 1e-3] * 3)
        return 1.0 / scale**2

    def met(self, sigma: dict) -> bool:
        return bool(
            np.max(sigma["translation_mm"]) <= self.translation_mm
            and np.max(sigma["rotation_deg"]) <= self.rotation_deg
        )


def criterion(information, kind: str, target: Target) -> np.ndarray:
    """The criterion (smaller is better) of total information (..., p, p)."""
    cov = camera_covariance(information)
    if kind == "a":
        return np.einsum("...ii,i->...", cov, target.weights())
    if kind == "d":
        return np.linalg.slogdet(cov)[1]
    raise ValueError(f"unknown criterion {kind!r}; known: {', '.join(CRITERIA)}")


def greedy(information, candidate_information, count: int, kind: str = "a", target: Target = Target()) -> list[int]:
    """Indices of ``count`` distinct candidates, in the order chosen, starting from ``information``."""
    total = np.array(information, float)
    chosen: list[int] = []
    free = np.ones(len(candidate_information), bool)
    for _ in range(min(count, len(candidate_information))):
        scores = criterion(total + candidate_information, kind, target)
        scores[~free] = np.inf
        best = int(np.argmin(scores))
        chosen.append(best)
        free[best] = False
        total = total + candidate_information[best]
    return chosen


def sigma_curve(prior, pose_information) -> pd.DataFrame:
    """Predicted 1σ of camera_in_base after each pose, in order: ``poses`` and `SIGMA_COLUMNS`."""
    totals = prior + np.cumsum(pose_information, axis=0)
    rows = []
    for k, total in enumerate(totals, start=1):
        sigma = predicted_sigma(total)
        rows.append([k, *sigma["rotation_deg"], *sigma["translation_mm"]])
    return pd.DataFrame(rows, columns=["poses", *SIGMA_COLUMNS])


def first_enough(curve: pd.DataFrame, target: Target, minimum: int = 1) -> int | None:
    """The stopping rule: the smallest number of poses (≥ ``minimum``) meeting ``target``, or None."""
    for _, row in curve.iterrows():
        sigma = {
            "rotation_deg": row[SIGMA_COLUMNS[:3]].to_numpy(float),
            "translation_mm": row[SIGMA_COLUMNS[3:]].to_numpy(float),
        }
        if row["poses"] >= minimum and target.met(sigma):
            return int(row["poses"])
    return None
