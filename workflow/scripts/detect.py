"""frames.csv, points.csv, detection_poses.csv and the detect figures of one session, any target
(snakemake `script:` of rule detect)."""

from spotcal.rule import run

run("spotcal.detect.stage:detect", snakemake)  # noqa: F821
