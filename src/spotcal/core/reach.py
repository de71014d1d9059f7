"""Poses the IRp-6 arm provably cannot reach: its closed-form inverse kinematics, used only to say no.

`spotcal.core.kinematics.solve_ik` searches numerically and, for a pose out of reach, spends three quarters
of the planner's time failing from every start. For a chain of the IRp-6p's shape (column about z,
three parallel pitch joints, a wrist roll about the forearm and a flange turn whose axis is
perpendicular to it, the tool straight along the flange axis) every solution is known in closed
form: the wrist centre lies on the flange axis behind the tool, which fixes the column angle (two
ways), the roll (two signs) and the forearm direction, and the two-link arm reaches the pitch joint
with the elbow up or down. When each of these eight is outside the joint limits by a clear margin,
and none is near a singularity where a numerical solution could sit far from the exact ones, no
search can succeed and ``out_of_reach`` says so; otherwise it says nothing (False) and the search
runs as before. Any other chain (irp6ot's track, a user's URDF) is never judged.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .robot import Robot
from .transforms import Transform

JOINTS = ("JointModelRZ", "JointModelRY", "JointModelRY", "JointModelRY", "JointModelRX", "JointModelRZ")
# A numerical solution counts when it reaches the pose within 1e-10 (kinematics.IK_TOLERANCE). Away from
# the singularities below, joint angles move by at most ~1e3 times that for such an error, far
# inside MARGIN_RAD: a branch outside the limits by more is outside for every numerical solution too.
MARGIN_RAD = 1e-6
SINGULAR = 1e-3  # sin(roll), wrist centre off the column axis (m): nearer, no judgement
STRETCHED = 1e-6  # |cos(elbow)| this near 1: arm straight or folded, no judgement


@dataclass(frozen=True)
class Chain:
    lower_arm_m: float
    upper_arm_m: float
    wrist_m: float  # pitch joint to the roll/turn axes
    tool_m: float  # turn axis to the effector, along the flange z axis
    flange: np.ndarray  # fixed rotation before the turn joint


def _close(a, b) -> bool:
    return bool(np.allclose(a, b, rtol=0, atol=1e-12))


@lru_cache(maxsize=8)
def chain_of(robot: Robot) -> Chain | None:
    """The IRp-6p-shaped chain of ``robot``, or None when its URDF is of another shape."""
    model = robot.model
    if model.nq != 6 or tuple(model.joints[i].shortname() for i in range(1, 7)) != JOINTS:
        return None
    place = [model.jointPlacements[i] for i in range(1, 7)]
    frame = model.frames[robot.frame_id]
    pitch = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])  # the upper arm's quarter turn
    lengths = [
        place[2].translation[0],
        place[3].translation[0],
        place[4].translation[0],
        frame.placement.translation[2],
    ]
    expected = [(0, 0, 0), (0, 0, 0), (lengths[0], 0, 0), (lengths[1], 0, 0), (lengths[2], 0, 0), (0, 0, 0)]
    shaped = (
        all(_close(p.translation, t) for p, t in zip(place, expected))
        and all(_close(place[i].rotation, np.eye(3)) for i in (0, 1, 3, 4))
        and _close(place[2].rotation, pitch)
        and _close(place[5].rotation @ [0, 0, 1], [0, 1, 0])  # flange axis perpendicular to the roll axis
        and frame.parentJoint == 6
        and _close(frame.placement.rotation, np.eye(3))
        and _close(frame.placement.translation[:2], [0, 0])
    )
    return Chain(*lengths, np.array(place[5].rotation)) if shaped else None


def _rot(axis: int, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    m = np.eye(3)
    m[i, i], m[i, j], m[j, i], m[j, j] = c, -s, s, c
    return m


def branches(chain: Chain, effector_in_base: Transform) -> list[np.ndarray] | None:
    """The eight closed-form joint solutions (some unreachable ones left out), or None near a
    singularity, where they say nothing about a numerical search."""
    rotation, z = effector_in_base.rotation, effector_in_base.rotation[:, 2]
    wrist = effector_in_base.translation_m - chain.tool_m * z
    if math.hypot(wrist[0], wrist[1]) < SINGULAR:
        return None
    a2, a3 = chain.lower_arm_m, chain.upper_arm_m
    found = []
    for q1 in (math.atan2(wrist[1], wrist[0]), math.atan2(wrist[1], wrist[0]) + math.pi):
        column = _rot(2, q1)
        w, zc = column.T @ wrist, column.T @ z
        for q5 in (math.acos(min(max(zc[1], -1.0), 1.0)), -math.acos(min(max(zc[1], -1.0), 1.0))):
            s5 = math.sin(q5)
            if abs(s5) < SINGULAR:
                return None
            phi = math.atan2(zc[0] / s5, zc[2] / s5)  # forearm direction in the arm's plane
            r, h = w[0] - chain.wrist_m * math.cos(phi), w[2] + chain.wrist_m * math.sin(phi)
            c3 = (r * r + h * h - a2 * a2 - a3 * a3) / (2 * a2 * a3)
            if abs(abs(c3) - 1) < STRETCHED:
                return None
            if abs(c3) > 1:
                continue
            for elbow in (math.acos(c3), -math.acos(c3)):
                q2 = math.atan2(-h, r) - math.atan2(a3 * math.sin(elbow), a2 + a3 * math.cos(elbow))
                turn = (column @ _rot(1, phi) @ _rot(0, q5) @ chain.flange).T @ rotation
                q6 = math.atan2(turn[1, 0], turn[0, 0])
                found.append(np.array([q1, q2, elbow - math.pi / 2, phi - q2 - elbow, q5, q6]))
    return found


def _within(q: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> bool:
    """Whether some turn of each joint angle by whole revolutions lies within the limits (and margin)."""
    low, high = lower - MARGIN_RAD, upper + MARGIN_RAD
    shifted = q + 2 * np.pi * np.ceil((low - q) / (2 * np.pi))
    return bool(np.all(shifted <= high))


def out_of_reach(robot: Robot, effector_in_base: Transform, lower, upper) -> bool:
    """True only when no joint angles within [lower, upper] put the effector at ``effector_in_base``
    (an IRp-6p-shaped chain, away from singularities); False means "may be reachable"."""
    chain = chain_of(robot)
    if chain is None:
        return False
    solutions = branches(chain, effector_in_base)
    if solutions is None:
        return False
    return not any(_within(q, np.asarray(lower, float), np.asarray(upper, float)) for q in solutions)
