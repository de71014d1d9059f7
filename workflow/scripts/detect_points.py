"""frames.csv, points.csv and the detect figures of a session of any target
(snakemake `script:` of rule detect_points)."""

from spotcal.rule import run

run("spotcal.detect.stage:detect_points", snakemake)  # noqa: F821
