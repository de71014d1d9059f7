"""Greedy next-best-pose choice by predicted covariance, the predicted-1σ curve and the stopping rule.

Each step adds the candidate that most improves the criterion of the camera_in_base covariance
(the 6×6 block of the inverse total information, plate_in_effector marginalised when estimated):

* ``a`` (default): A-optimal in target units, Σ_k σ_k² / target_k² over the three rotation and
  three translation components: what the stopping rule looks at;
* ``d``: D-optimal, log det of the covariance (unit-free, the volume of the error ellipsoid).

With an arm error model the criterion takes its parameters' block too, each in the units of what it
moves (``arm_weights``), and the chosen set can be improved by one-for-one swaps (`exchange`).

Greedy selection is the standard approximation to the combinatorial optimal design; D-optimality
is submodular, so greedy is within (1 − 1/e) of the best set for that criterion.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..calibrate.robust import MIN_KEPT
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


def criterion(information, kind: str, target: Target, arm_weights=None) -> np.ndarray:
    """The criterion (smaller is better) of total information (..., p, p). ``arm_weights`` (q,):
    the last q parameters are an arm error model's, each weighted by 1 / target² of what it moves
    (`general.arm_weights`), and counted beside the sensor's: a fit predicts other poses through
    them, so a set that leaves them undetermined is not a good one."""
    full = np.linalg.inv(information)
    weights = target.weights()
    index = np.arange(6)
    if arm_weights is not None and len(arm_weights):
        size = information.shape[-1]
        index = np.concatenate([index, np.arange(size - len(arm_weights), size)])
        weights = np.concatenate([weights, arm_weights])
    cov = full[..., index[:, None], index]
    if kind == "a":
        return np.einsum("...ii,i->...", cov, weights)
    if kind == "d":
        return np.linalg.slogdet(cov)[1]
    raise ValueError(f"unknown criterion {kind!r}; known: {', '.join(CRITERIA)}")


def greedy(
    information, candidate_information, count: int, kind: str = "a", target: Target = Target(), arm_weights=None
) -> list[int]:
    """Indices of ``count`` distinct candidates, in the order chosen, starting from ``information``
    (``arm_weights``: as `criterion`)."""
    total = np.array(information, float)
    chosen: list[int] = []
    free = np.ones(len(candidate_information), bool)
    for _ in range(min(count, len(candidate_information))):
        scores = criterion(total + candidate_information, kind, target, arm_weights)
        scores[~free] = np.inf
        best = int(np.argmin(scores))
        chosen.append(best)
        free[best] = False
        total = total + candidate_information[best]
    return chosen


def exchange(
    information, candidate_information, chosen, kind: str = "a", target: Target = Target(), arm_weights=None
) -> list[int]:
    """``chosen`` improved by one-for-one swaps with the other candidates (Fedorov's exchange)
    until none lowers the criterion; each place keeps its position in the order. Greedy alone
    goes wrong from a bare prior when one pose determines none of the parameters (an arm model's
    many): its first picks are all but arbitrary, and later ones cannot undo them."""
    chosen = list(chosen)
    best = criterion(information + candidate_information[chosen].sum(axis=0), kind, target, arm_weights)
    improved = True
    while improved:
        improved = False
        for place in range(len(chosen)):
            rest = information + candidate_information[chosen].sum(axis=0) - candidate_information[chosen[place]]
            scores = criterion(rest + candidate_information, kind, target, arm_weights)
            scores[chosen] = np.inf
            swap = int(np.argmin(scores))
            if scores[swap] < best * (1 - 1e-9):
                chosen[place], best, improved = swap, scores[swap], True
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
