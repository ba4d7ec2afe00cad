# SLURM: `snakemake --profile profiles/slurm --config budget=paper` from a login node.
# Needs `pip install snakemake-executor-plugin-slurm` (in the [slurm] and [test] extras).
#
# Every training run is one SLURM job with the rule's own standard resources: threads -> --cpus-per-task,
# mem_mb -> --mem, runtime (minutes) -> --time, gpu -> --gpus (only with --config device=cuda).
# The aggregate and report rules are localrules: they run here, after the jobs they read.
executor: slurm
jobs: 200                       # jobs queued at once; the scheduler decides how many run
latency-wait: 60                # shared filesystems show a finished job's files late
rerun-incomplete: true
printshellcmds: true
show-failed-logs: true
keep-going: true                # one failed seed must not cancel hundreds of queued ones
default-resources:
  mem_mb: 2048
  runtime: 30
  # Site-specific, left to you: uncomment and fill in, or pass --slurm-no-account / --default-resources.
  # slurm_account: "my-project"
  # slurm_partition: "cpu"
# Clusters without job accounting (sacct fails there) also need:
#   --slurm-status-command squeue --slurm-no-account
