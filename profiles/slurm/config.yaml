# Run the pipeline on a SLURM cluster (docs/cluster.md):
#   snakemake --workflow-profile none --profile profiles/slurm --config raw_dir=... results_dir=...
# (--workflow-profile none: profiles/default's `cores: 2`, meant for a workstation, would cap every
# job's threads at 2.) Every rule becomes one job submitted by the official snakemake-executor-plugin-slurm.
executor: slurm
jobs: 100                 # jobs queued at once; one session's stages run in sequence anyway
latency-wait: 60          # shared file systems show outputs late
retries: 1                # a node lost mid-job (or a job over its time) is retried once, with twice the time
rerun-incomplete: true
keep-going: true          # one broken session does not stop the others
printshellcmds: true
# What each job asks for, from the measurements in docs/cluster.md (benchmarks/scale.py: a board
# session's stages up to 300 views and 8 Mpx; benchmarks/pipeline.py: the four-dot sessions' jobs):
# the threads a job uses (--cpus-per-task), its peak memory with room to spare, and its time for
# the largest sessions measured, doubled on the retry. Your site's partition and account go under
# default-resources (slurm_partition, slurm_account; without an account the plugin guesses it).
set-threads:
  detect: 4               # one view a thread (docs/detection.md); the rest of a job is one thread
  simulate: 4             # frames compressed while the next are rendered
  plan_study: 2
default-resources:
  mem_mb: 1000
  runtime: "10 * attempt" # minutes
set-resources:
  detect:
    mem_mb: 3000
    runtime: "30 * attempt"
  calibrate: &calibration  # the calibration jobs that also run the thesis's analysis or plan alike
    mem_mb: 2000
    runtime: "60 * attempt"
  calibrate_plan: *calibration
  calibrate_thesis: *calibration
  calibrate_thesis_plan: *calibration
  simulate:
    mem_mb: 2000
    runtime: "30 * attempt"
  plan_study:
    mem_mb: "2000 * attempt"  # not measured: twice the memory on the retry too
    runtime: "60 * attempt"
