# Used automatically by `snakemake` in this folder (Snakemake's workflow profile).
# Local runs: one-thread training jobs side by side (two one-thread jobs beat one two-thread job on 2 cores).
rerun-incomplete: true
show-failed-logs: true
# Quiet about each job's details (rule, wildcards, resources, shell command, host, reason): what is left is the
# job counts, Snakemake's "N of M steps" and, after each finished run, the harness's progress line with an ETA.
# A failed job prints the end of its log itself (harness.pipeline.workflow.logged), since that quiets
# Snakemake's own.
# `--quiet host` on the command line brings the job details back.
quiet: [rules, host, reason]
default-resources:
  mem_mb: 2048
  runtime: 30
