"""Next-best-pose planning and the stopping rule (docs/planning.md).

``candidates`` builds usable arm poses; ``information`` the predicted information each pose adds
about ``camera_in_base``; ``planner`` the greedy choice, the predicted-1σ curve and the stopping
rule; ``study`` the simulated comparison with random and hand-chosen poses.

Offers to other packages only its stage functions (``stage``: `plan_poses`, run in a calibration
session's calibration job by `spotcal.jobs`; `plan_study`, a rule's) and ``spotcal plan`` (``cli``);
the report reads its outputs from disk.
"""
