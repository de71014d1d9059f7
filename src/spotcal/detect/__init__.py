"""Spot recognition (thesis §3.1): from one frame to the four numbered dots, or a named reason;
other targets' points by OpenCV (``boards``, ``points``).

threshold -> segment -> recognise (size, numbering eq. 5-7, geometry) -> centres. Offers:

* ``stage``: the rules `detect_dots`, `detect_points`; ``cli``: ``spotcal detect``
* ``pipeline``: `detect_session` (a session's frames.csv with the per-pose rule of §4.2)
* ``frame``: `detect_frame`; ``threshold``, ``segment``, ``recognise``: its steps (notebooks, exercises)
* ``accuracy``: detected dots against truth_dots.csv (benchmarks)
"""
