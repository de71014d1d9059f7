"""Spot recognition (thesis §3.1): from one frame to the four numbered dots, or a named reason.

threshold -> segment -> recognise (size, numbering eq. 5-7, geometry) -> centres; `pipeline`
applies it to a session with the per-pose rule of §4.2, `testing` is FraDIA's testing mode.
"""
