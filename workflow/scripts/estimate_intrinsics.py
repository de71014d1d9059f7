"""camera.json of a session of any target, given or estimated from its own views
(snakemake `script:` of rule estimate_intrinsics)."""

from spotcal.rule import run

run("spotcal.intrinsics.stage:estimate_intrinsics", snakemake)  # noqa: F821
