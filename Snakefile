# The claims harness as a DAG: every claim file -> seeded runs -> one aggregate per claim -> its figures
# -> one report.
#
#   snakemake --cores 2                                  # the reduced budget, every claim
#   snakemake --cores 2 --config budget=smoke            # plumbing check (minutes)
#   snakemake --cores 2 --config claims=sac-reference    # one claim (comma-separated for several); the report
#                                                        # still shows every other claim that has results
#   snakemake --profile profiles/slurm --config budget=paper   # on a SLURM cluster
#   snakemake --cores 8 --resources gpu=1 --config device=cuda   # training runs on a GPU
#   snakemake --cores 2 --config matmul_precision=medium         # bf16 matmuls (recorded; README: Benchmark)
#
# The logic lives in harness/pipeline/workflow.py (unit-tested); this file only names rules, files and resources.

import sys

from harness.pipeline.workflow import NAME_PATTERN, Pipeline, WorkflowError, logged

try:
    pipeline = Pipeline(config)
except WorkflowError as error:  # a bad claim file or --config value: its one line, no Snakefile traceback
    print(error, file=sys.stderr)
    sys.exit(2)
SOFTWARE = "profiles/conda/environment.yaml"


report: "harness/report/captions/workflow.rst"


wildcard_constraints:
    budget="smoke|reduced|paper",
    claim=NAME_PATTERN,
    condition=NAME_PATTERN,
    task=NAME_PATTERN,
    seed=r"\d+",


onstart:
    # One overall progress line (with an ETA) after each finished run; the profile keeps Snakemake's own quiet.
    print(pipeline.write_progress_plan(pipeline.job_slots(workflow)), flush=True)


localrules:
    all,
    look,
    aggregate,
    figures,
    report,


rule all:
    input:
        pipeline.report_files,


rule run:
    wildcard_constraints:
        claim=pipeline.selected_claims_pattern,
    input:
        # A model-fitting run reads its data run's snapshots (declared outputs of that run); others need nothing.
        # ancient: the data run orders the jobs but its folder's time never reruns the fit (in a fresh clone the
        # committed data runs may be checked out after their fits, and their snapshots are not committed); a
        # changed data run still reruns it, its config hash being part of the fit's.
        data=ancient(pipeline.data_run_inputs),
    output:
        directory("results/{budget}/runs/{claim}/{condition}/{task}/seed{seed}"),
    log:
        "results/{budget}/logs/{claim}/{condition}/{task}/seed{seed}.log",
    params:
        config_hash=pipeline.config_hash,
        device=pipeline.run_device,
        matmul_precision=pipeline.matmul_precision,
    threads: 1
    # Transient failures (a node lost, an OOM-killed neighbour): the rerun resumes from the run's checkpoint.
    retries: 2
    conda:
        SOFTWARE
    resources:
        mem_mb=pipeline.mem_mb,
        runtime=pipeline.runtime,
        gpu=pipeline.gpu,
    shell:
        logged(
            "python -m harness run --claim {wildcards.claim} --condition {wildcards.condition} --task {wildcards.task}"
            " --seed {wildcards.seed} --budget {wildcards.budget} --threads {threads} --device {params.device}"
            " --matmul-precision {params.matmul_precision}"
        ) + f"; python -m harness.pipeline.progress {pipeline.progress_plan}"


checkpoint look:
    # A budget in stages: each look's verdict decides whether the next stage's runs are made (harness/analysis/looks.py).
    wildcard_constraints:
        claim=pipeline.selected_claims_pattern,
        look=r"\d+",
    input:
        runs=pipeline.run_dirs_of_look,
        claim="claims/{claim}.yaml",
    output:
        "results/{budget}/claims/{claim}/looks/look{look}.json",
    log:
        "results/{budget}/logs/{claim}/look{look}.log",
    conda:
        SOFTWARE
    shell:
        logged("python -m harness look --claim {wildcards.claim} --budget {wildcards.budget} --look {wildcards.look}")


rule aggregate:
    wildcard_constraints:
        claim=pipeline.selected_claims_pattern,
    input:
        runs=lambda wildcards: pipeline.run_dirs_of_claim(wildcards, checkpoints),
        claim="claims/{claim}.yaml",
    output:
        # update: Snakemake keeps (and backs up) these before the job instead of deleting them, so that
        # `harness aggregate` can find its last inputs digest in provenance.json and keep outputs whose inputs
        # did not change (a fresh clone's file times plan every aggregate; each then takes seconds, not minutes).
        stats=update("results/{budget}/claims/{claim}/stats.json"),
        provenance=update("results/{budget}/claims/{claim}/provenance.json"),
    log:
        "results/{budget}/logs/{claim}/aggregate.log",
    conda:
        SOFTWARE
    shell:
        logged("python -m harness aggregate --claim {wildcards.claim} --budget {wildcards.budget}")


rule figures:
    # Pictures from the numbers alone: a changed figure re-draws here and re-aggregates nothing (its own digest,
    # in figures/provenance.json, keeps unchanged figures as update() keeps unchanged aggregates).
    wildcard_constraints:
        claim=pipeline.selected_claims_pattern,
    input:
        stats="results/{budget}/claims/{claim}/stats.json",
    output:
        figures=report(
            update(directory("results/{budget}/claims/{claim}/figures")),
            patterns=["{name}.png"],
            caption="harness/report/captions/figure.rst",
            category="Figures",
            subcategory="{claim}",
        ),
    log:
        "results/{budget}/logs/{claim}/figures.log",
    conda:
        SOFTWARE
    shell:
        logged("python -m harness figures --claim {wildcards.claim} --budget {wildcards.budget}")


rule report:
    input:
        stats=pipeline.stats_files,
        figures=pipeline.figure_dirs,
        claims=pipeline.claim_files,
    output:
        # report/ at the default budget (the published report), report/<budget>/ at any other
        html=pipeline.report_files[0],
        pdf=pipeline.report_files[1],
        figures=directory(pipeline.report_figures),
    log:
        f"results/{pipeline.budget}/logs/report.log",
    conda:
        SOFTWARE
    params:
        budget=pipeline.budget,
        claims=pipeline.claim_arguments,
        output=pipeline.report_dir,
    shell:
        logged("python -m harness report --budget {params.budget} --output {params.output} {params.claims}")
