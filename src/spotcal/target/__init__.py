"""Printable calibration targets: ``spotcal target OUT`` writes OUT.pdf and OUT.svg of a target of
``spotcal-session/2`` at exact scale, with a scale bar and the session.yaml block that describes it.

Offers only the sub-command (``cli``); ``spec`` and ``sheet`` are its own.
"""
