"""The digital twin of the thesis lab: simulated sessions with ground truth (docs/simulator.md)."""

from .options import Options
from .simulate import simulate_session

__all__ = ["Options", "simulate_session"]
