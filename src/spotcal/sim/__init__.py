"""The digital twin of the thesis lab: simulated sessions with ground truth (docs/simulator.md)."""

from .options import Options

__all__ = ["Options", "simulate_session"]


def __getattr__(name: str):
    if name == "simulate_session":
        # on first use: it pulls in the arm's kinematics (Pinocchio), which the command line of a
        # module that reads only the lab's geometry and colours (sim.scene, sim.render) never needs
        from .simulate import simulate_session

        return simulate_session
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
