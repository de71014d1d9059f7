"""The digital twin of the thesis lab: simulated sessions with ground truth (docs/simulator.md).

Offers: `simulate_session` and `Options` (here), ``stage`` (the rule) and ``cli`` (``spotcal
simulate``); to the planner (``plan``): ``arm`` (inverse kinematics, the controller's reading),
``scenarios`` (`stream`, `IMAGE_MARGIN_PX`, `MAX_FACING_DEG`); to the planner and the printable
targets (``target``): ``scene`` (the lab's geometry) and ``render`` (how targets are drawn,
`THESIS_CHROMA_NOISE_SIGMA`).
"""

from .options import Options

__all__ = ["Options", "simulate_session"]


def __getattr__(name: str):
    if name == "simulate_session":
        # on first use: it pulls in the arm's kinematics (Pinocchio), which the command line of a
        # module that reads only the lab's geometry and colours (sim.scene, sim.render) never needs
        from .simulate import simulate_session

        return simulate_session
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
