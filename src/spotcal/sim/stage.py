"""What the simulate rules call (workflow/rules/simulate.smk): one declared session, written where
the rule's outputs say."""

from __future__ import annotations

import logging
from pathlib import Path

from .simulate import simulate_session as render_session

log = logging.getLogger("spotcal.sim")


def simulate_session(session_yaml, poses, truth, truth_dots, frames, spec: dict, threads: int = 1) -> Path:
    """Render the four-dot session ``spec`` declares (config simulated_sessions: scenario, seed,
    options) into the folder of ``session_yaml``, its frames written on ``threads`` threads;
    ``poses``, ``truth``, ``truth_dots``, ``frames`` are the files and folder it writes there."""
    return _render(session_yaml, frames, spec, threads)


def simulate_board_session(session_yaml, poses, truth, truth_points, frames, spec: dict, threads: int = 1) -> Path:
    """The same for a board scenario (spotcal-session/2), whose truth per frame is truth_points.csv."""
    return _render(session_yaml, frames, spec, threads)


def _render(session_yaml, frames, spec: dict, threads: int) -> Path:
    options = dict(spec)
    scenario, seed = options.pop("scenario"), options.pop("seed", 0)
    folder = render_session(Path(session_yaml).parent, scenario, seed, threads, **options)
    count = len(list(Path(frames).glob("*.png")))
    log.info("%s: scenario %s, seed %d, options %s: %d frames", folder, scenario, seed, options, count)
    return folder
