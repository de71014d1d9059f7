"""The localise figures and localise_figures.json of one session (snakemake `script:` of rule localise_figures)."""

from spotcal.rule import run

run("spotcal.localise.stage:localise_figures", snakemake)  # noqa: F821
