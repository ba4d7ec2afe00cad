"""The DAG around the stages: what the Snakefile asks of the claims (harness/pipeline/workflow.py), the overall
progress line with its ETA, and `harness status`."""
