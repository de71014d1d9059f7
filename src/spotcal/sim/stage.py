"""What the simulate rule calls (workflow/rules/simulate.smk): one declared session, written where
the rule's outputs say."""

from __future__ import annotations

import logging
from pathlib import Path

from .simulate import simulate_session as render_session

log = logging.getLogger("spotcal.sim")


def simulate(session_yaml, poses, truth, truth_points, frames, spec: dict, threads: int = 1) -> Path:
    """Render the session ``spec`` declares (config simulated_sessions: scenario, seed, options), of
    any target, into the folder of ``session_yaml``, its frames written on ``threads`` threads;
    ``poses``, ``truth``, ``truth_points``, ``frames`` are the files and folder it writes there."""
    return _render(session_yaml, frames, spec, threads)


def _render(session_yaml, frames, spec: dict, threads: int) -> Path:
    options = dict(spec)
    scenario, seed = options.pop("scenario"), options.pop("seed", 0)
    folder = render_session(Path(session_yaml).parent, scenario, seed, threads, **options)
    count = len(list(Path(frames).glob("*.png")))
    log.info("%s: scenario %s, seed %d, options %s: %d frames", folder, scenario, seed, options, count)
    return folder
