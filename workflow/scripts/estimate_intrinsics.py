"""camera.json of a session of any target, given or estimated from its own views
(snakemake `script:` of rule estimate_intrinsics)."""

from spotcal.intrinsics.stage import estimate_intrinsics
from spotcal.rule import run

run(estimate_intrinsics, snakemake)  # noqa: F821
