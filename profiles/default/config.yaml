# Picked up by a plain `snakemake` in this folder (no --profile needed); flags override it.
cores: 2
rerun-incomplete: true    # a run interrupted mid-job redoes that job instead of stopping
keep-going: true          # one broken session does not stop the others
