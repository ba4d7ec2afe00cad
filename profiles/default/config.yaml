# Used automatically by `snakemake` in this folder (Snakemake's workflow profile).
# Local runs: one-thread training jobs side by side (two one-thread jobs beat one two-thread job on 2 cores).
rerun-incomplete: true
printshellcmds: true
show-failed-logs: true
default-resources:
  mem_mb: 2048
  runtime: 30
