"""Dot positions in the camera frame (thesis §3.2): ``thesis`` the Nelder–Mead method with the
weighted average (eq. 34), ``pnp`` IPPE-square and Appendix B beside it, ``tables`` its results
tables, ``accuracy`` against truth, ``experiments`` the still-plate figures' tables (Fig. 13-18).

Offers to other packages only its rules (``stage``: `localise_dots`, `localise_figures`) and
``spotcal localise`` (``cli``); the calibration reads its tables from disk, not its modules.
"""
