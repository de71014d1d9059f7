"""positions.csv and pose_positions.csv of one session (§3.2) (snakemake `script:` of rule localise_dots)."""

from spotcal.rule import run

run("spotcal.localise.stage:localise_dots", snakemake)  # noqa: F821
