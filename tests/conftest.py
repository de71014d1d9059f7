"""Shared fixtures: simulated sessions rendered once per test run (treat their files as read-only)."""

from __future__ import annotations

import pytest

from spotcal.sim import simulate_session

LAB_SEED = 2009  # the seed config/config.yaml uses for the default lab session


@pytest.fixture(scope="session")
def make_session(tmp_path_factory):
    """make_session(scenario, seed=0, **options) -> session folder, rendered once per distinct arguments.

    The folder is named after the scenario (so load_session(...).name == scenario).
    Small sessions are cheap: e.g. make_session("lab", 1, poses=5, frames=2).
    """
    cache = {}

    def make(scenario: str, seed: int = 0, **options):
        key = (scenario, seed, tuple(sorted((k, repr(v)) for k, v in options.items())))
        if key not in cache:
            parent = tmp_path_factory.mktemp(f"sim_{scenario}_{seed}")
            cache[key] = simulate_session(parent / scenario, scenario, seed, **options)
        return cache[key]

    return make


@pytest.fixture(scope="session")
def lab_session(make_session):
    """The full default lab session (17 poses x 10 frames, seed 2009), rendered once (~7 s)."""
    return make_session("lab", LAB_SEED)
