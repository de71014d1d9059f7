# Run the pipeline on a SLURM cluster (docs/cluster.md): `snakemake --profile profiles/slurm`.
# Every rule becomes one job submitted by the official snakemake-executor-plugin-slurm.
executor: slurm
jobs: 100                 # jobs queued at once; one session's stages run in sequence anyway
latency-wait: 60          # shared file systems show outputs late
retries: 1                # a node lost mid-job is retried once
rerun-incomplete: true
printshellcmds: true
default-resources:
  runtime: 15             # minutes; a session's slowest stage takes well under this
  mem_mb: 2000
  cpus_per_task: 1
  slurm_partition: ""     # set to your site's partition (or export SBATCH_PARTITION)
  slurm_account: ""       # set to your account where the site requires one
set-resources:
  report_session:
    runtime: 10
