"""frames.csv, detection_poses.csv and the detect figures of one session (snakemake `script:` of rule detect_dots)."""

from spotcal.rule import run

run("spotcal.detect.stage:detect_dots", snakemake)  # noqa: F821
