"""camera.json and the intrinsics figures of one session of a target other than the four-dot plate
(snakemake `script:` of rule intrinsics)."""

from spotcal.rule import run

run("spotcal.intrinsics.stage:estimate_intrinsics", snakemake)  # noqa: F821
