"""The claims harness: check claim files, run them, aggregate their runs into verdicts, and render the report.

Its commands are the subparsers below, which `harness --help` lists (also as `python -m harness`; `bench-one` is
bench's own one-measurement worker).

Exit codes: 0 success, 2 bad input (a claim file, a run directory, an argument), 1 anything else.
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
from pathlib import Path
from typing import Sequence

from harness.spec.claims import BUDGET_NAMES, Claim, ClaimError, claim_paths, load_claim
from harness.run.seeding import MATMUL_PRECISIONS
from harness.spec.tasks import PATH_COMPONENT

BAD_INPUT = 2


def _configure_logging(verbose: bool = False) -> None:
    logging.basicConfig(
        level=logging.DEBUG if verbose else logging.INFO,
        format="%(asctime)s %(levelname)s %(name)s: %(message)s",
        datefmt="%H:%M:%S",
        stream=sys.stderr,
    )
    logging.getLogger("fontTools").setLevel(logging.WARNING)  # WeasyPrint's font subsetting is chatty


def _load(claims_dir: str, claim_id: str) -> Claim:
    if not PATH_COMPONENT.match(claim_id):
        raise ClaimError(claims_dir, [("", f"claim id {claim_id!r} must match [a-z0-9][a-z0-9._-]*")])
    return load_claim(Path(claims_dir) / f"{claim_id}.yaml")


def cmd_validate(args: argparse.Namespace) -> int:
    # A folder stands for the claim files in it, as the default (`--claims`, claims/) does.
    arguments = args.paths or [args.claims]
    folders = [p for p in arguments if Path(p).is_dir()]
    paths = [q for p in arguments for q in (claim_paths(p) if Path(p).is_dir() else [Path(p)])]
    if not paths:
        print(f"{', '.join(folders)}: no claim files (*.yaml)", file=sys.stderr)
        return BAD_INPUT
    failed = False
    for path in paths:
        try:
            claim = load_claim(path)
        except ClaimError as error:
            print(error, file=sys.stderr)
            failed = True
        else:
            problems = design_and_amendment_problems(claim, args.results)
            for field, message in problems[0]:
                print(f"{path}: {field}: {message}", file=sys.stderr)
            if problems[0]:
                failed = True
                continue
            print(f"{path}: ok ({_count(len(claim.experiment.conditions), 'condition')}, "
                  f"{_count(len(claim.experiment.tasks), 'task')})")
            for note in problems[1]:
                print(f"{path}: {note}")
    return BAD_INPUT if failed else 0


def design_and_amendment_problems(claim: Claim, results: str) -> tuple[list[tuple[str, str]], list[str]]:
    """(errors, notes): designs that cannot decide at a budget not declared descriptive
    (harness/analysis/design_plan.py),
    and rules, controls or designs changed since a committed aggregate without an amendment entry."""
    from harness.analysis.design_plan import design_problems
    from harness.analysis.preregistration import committed_changes

    errors, notes = design_problems(claim, results)
    errors += [("amendments", f"{change}: add an entry saying what changed and what had been seen")
               for change in committed_changes(claim, results)]
    return errors, notes


def cmd_schema(args: argparse.Namespace) -> int:
    from harness.report.schema_docs import claim_json_schema, claim_markdown_reference, update_readme_reference

    if args.readme:
        update_readme_reference(Path(args.readme))
        return 0
    text = claim_markdown_reference() if args.markdown else json.dumps(claim_json_schema(), indent=2) + "\n"
    if args.output:
        Path(args.output).write_text(text, encoding="utf-8")
    else:
        sys.stdout.write(text)
    return 0


def cmd_run(args: argparse.Namespace) -> int:
    from harness.run.runner import RunError, run_one
    from harness.spec.runs import RunSpec

    _configure_logging(args.verbose)
    claim = _load(args.claims, args.claim)
    if args.budget not in BUDGET_NAMES:
        raise ClaimError(args.claims, [("", f"unknown budget {args.budget!r} (known: {', '.join(BUDGET_NAMES)})")])
    problems = []
    if args.condition not in claim.conditions_for(args.budget):
        problems.append(("condition", f"{args.condition!r} is not a condition of budget {args.budget!r}"))
    try:
        task = claim.task_for_slug(args.task)
    except KeyError as error:
        problems.append(("task", str(error.args[0])))
    else:
        if task not in claim.tasks_for(args.budget):
            problems.append(("task", f"{task!r} is not a task of budget {args.budget!r}"))
    if not 0 <= args.seed < claim.budget(args.budget).seeds:
        problems.append(("seed", f"must be in 0..{claim.budget(args.budget).seeds - 1} at budget {args.budget!r}"))
    if problems:
        raise ClaimError(f"{args.claims}/{args.claim}.yaml", problems)
    spec = RunSpec(claim.id, args.condition, task, args.seed, args.budget)
    try:
        run_one(claim, spec, args.results, threads=args.threads, device=args.device,
                matmul_precision=args.matmul_precision)
    except RunError as error:
        print(f"error: {error}", file=sys.stderr)
        return BAD_INPUT
    return 0


def cmd_aggregate(args: argparse.Namespace) -> int:
    from harness.analysis.aggregate import aggregate_claim

    _configure_logging()
    claim = _load(args.claims, args.claim)
    aggregate_claim(claim, args.budget, args.results, strict=args.strict, force=args.force)
    return 0


def cmd_figures(args: argparse.Namespace) -> int:
    from harness.report.figure_stage import draw_figures
    from harness.spec.run_files import RunOutputError  # a missing or stale stats.json (StatsFileError) among them

    _configure_logging()
    claim = _load(args.claims, args.claim)
    try:
        draw_figures(claim, args.budget, args.results, force=args.force)
    except RunOutputError as error:
        print(f"error: {error}", file=sys.stderr)
        return BAD_INPUT
    return 0


def _count(n: int, noun: str) -> str:
    return f"{n} {noun}" + ("" if n == 1 else "s")


def cmd_docs(args: argparse.Namespace) -> int:
    from harness.report.doc_blocks import DocBlockError, load_published, write_docs

    try:
        published = load_published(args.claims, args.results, args.budget)
        changed = write_docs(Path(args.root), published)
    except DocBlockError as error:
        print(error, file=sys.stderr)
        return BAD_INPUT
    print(f"generated blocks of README.md and docs/*.md rendered from {args.results}/{args.budget} "
          f"({len(published.stats)} claims): " + (", ".join(str(doc) for doc in changed) + " changed" if changed
                                                  else "all current"))
    return 0


def cmd_look(args: argparse.Namespace) -> int:
    from harness.analysis.looks import write_look

    _configure_logging()
    claim = _load(args.claims, args.claim)
    stages = claim.budget(args.budget).stages
    if not stages or not 1 <= args.look <= len(stages):
        print(f"--look {args.look}: budget {args.budget!r} of claim {claim.id!r} has "
              f"{len(stages) if stages else 'no'} stages", file=sys.stderr)
        return BAD_INPUT
    print(write_look(claim, args.budget, args.results, args.look))
    return 0


def cmd_report(args: argparse.Namespace) -> int:
    from harness.report.render import render_report
    from harness.pipeline.workflow import report_folder

    _configure_logging()
    ids = args.claim or [p.stem for p in claim_paths(args.claims)]
    claims = [_load(args.claims, claim_id) for claim_id in ids]
    render_report(claims, args.budget, args.results, args.output or report_folder(args.budget))
    return 0


def cmd_status(args: argparse.Namespace) -> int:
    from harness.pipeline.status import claim_status, status_table

    ids = args.claim or [p.stem for p in claim_paths(args.claims)]
    rows = [claim_status(_load(args.claims, claim_id), args.budget, args.results) for claim_id in ids]
    if args.json:
        print(json.dumps([row.as_dict() for row in rows], indent=1))
    else:
        sys.stdout.write(status_table(rows))
    return 0


def cmd_export(args: argparse.Namespace) -> int:
    from harness.analysis.export import runs_frame, write_frame

    try:
        frame = runs_frame(args.results, args.budget, args.claims, args.claim)
        if args.output:
            write_frame(frame, args.output)
    except ValueError as error:
        print(error, file=sys.stderr)
        return BAD_INPUT
    if not args.output:
        frame.to_csv(sys.stdout, index=False)
    else:
        claims = frame["claim"].nunique()
        print(f"{args.output}: {len(frame)} rows of {claims} claim{'' if claims == 1 else 's'} ({args.budget})")
    return 0


def cmd_random_score(args: argparse.Namespace) -> int:
    from harness.run.evaluation import random_policy_score
    from harness.spec.tasks import TaskInfo, UnknownTask, task_info

    try:
        info = task_info(args.task)
    except UnknownTask as error:
        print(f"task: {error}", file=sys.stderr)
        return BAD_INPUT
    if not isinstance(info, TaskInfo):
        print(f"task: {args.task!r} is a {info.kind} study, not an environment", file=sys.stderr)
        return BAD_INPUT
    mean, std = random_policy_score(args.task, args.episodes, args.seed)
    print(json.dumps({"task": args.task, "episodes": args.episodes, "seed": args.seed, "mean": mean, "std": std}))
    return 0


def cmd_bench(args: argparse.Namespace) -> int:
    from harness.bench.run import run_bench

    threads = [int(t) for t in args.threads.split(",")]
    path = run_bench(Path(args.output), steps=args.steps, warmup=args.warmup, repeats=args.repeats, threads=threads,
                     update_repeats=args.update_repeats, compile_networks=args.compile)
    sys.stdout.write((path.parent / "bench.md").read_text(encoding="utf-8"))
    return 0


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("harness")
    except PackageNotFoundError:  # run from a source tree that was never installed
        return "unknown (not installed)"


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="harness", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    sub = parser.add_subparsers(dest="command", required=True)

    def common(p: argparse.ArgumentParser, results: bool = True) -> None:
        p.add_argument("--claims", default="claims", help="folder of claim files (default: claims)")
        if results:
            p.add_argument("--results", default="results", help="results folder (default: results)")

    p = sub.add_parser("validate", help="check claim files; report every bad one, exit 2 if any")
    p.add_argument("paths", nargs="*", help="claim files or folders of them (default: claims/*.yaml)")
    common(p)
    p.set_defaults(func=cmd_validate)

    p = sub.add_parser("schema", help="print the claim JSON Schema (or its Markdown field reference)")
    p.add_argument("--markdown", action="store_true", help="the field reference used in claims/README.md")
    p.add_argument("--output", help="write to this file instead of stdout")
    p.add_argument("--readme", help="regenerate the field reference inside this README (claims/README.md)")
    p.set_defaults(func=cmd_schema)

    p = sub.add_parser("run", help="train one (claim, condition, task, seed) at a budget")
    p.add_argument("--claim", required=True)
    p.add_argument("--condition", required=True)
    p.add_argument("--task", required=True, help="gymnasium id or its lower-case slug")
    p.add_argument("--seed", type=int, required=True)
    p.add_argument("--budget", default="reduced", choices=BUDGET_NAMES)
    p.add_argument("--threads", type=int, default=1, help="torch intra-op threads (default 1)")
    p.add_argument("--device", default="cpu", help="torch device (default cpu)")
    p.add_argument("--matmul-precision", default="highest", choices=MATMUL_PRECISIONS,
                   help="float32 matmul precision: highest = fp32 (default); medium allows bf16, faster where the "
                        "CPU has bf16 units, recorded in the run's manifest (docs/benchmark.md)")
    p.add_argument("--verbose", action="store_true")
    common(p)
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("aggregate", help="statistics and verdict of one claim from its runs (stats.json)")
    p.add_argument("--claim", required=True)
    p.add_argument("--budget", default="reduced", choices=BUDGET_NAMES)
    p.add_argument("--strict", action="store_true", help="refuse runs made by different code versions")
    p.add_argument("--force", action="store_true",
                   help="aggregate even where no input changed since the last aggregation (default: keep it)")
    common(p)
    p.set_defaults(func=cmd_aggregate)

    p = sub.add_parser("figures", help="one claim's figures, drawn from its stats.json")
    p.add_argument("--claim", required=True)
    p.add_argument("--budget", default="reduced", choices=BUDGET_NAMES)
    p.add_argument("--force", action="store_true",
                   help="draw even where stats.json and the figures' code are unchanged (default: keep them)")
    common(p)
    p.set_defaults(func=cmd_figures)

    p = sub.add_parser("docs", help="render every generated block of README.md and docs/*.md (verdicts, measured "
                                    "numbers, costs, the bench) from the claim files and the committed results")
    p.add_argument("--budget", default="reduced", choices=BUDGET_NAMES)
    p.add_argument("--root", default=".", help="the project root whose README.md and docs/ to render")
    common(p)
    p.set_defaults(func=cmd_docs)

    p = sub.add_parser("look", help="one look of a budget in stages: its verdict, and whether the next stage runs")
    p.add_argument("--claim", required=True)
    p.add_argument("--budget", default="reduced", choices=BUDGET_NAMES)
    p.add_argument("--look", type=int, required=True, help="1-based")
    common(p)
    p.set_defaults(func=cmd_look)

    p = sub.add_parser("report", help="render report/index.html and report/report.pdf from stats.json files")
    p.add_argument("--claim", action="append", help="claim id (repeatable; default: every claim file)")
    p.add_argument("--budget", default="reduced", choices=BUDGET_NAMES)
    p.add_argument("--output", help="report folder (default: report/ at the reduced budget, else report/<budget>/)")
    common(p)
    p.set_defaults(func=cmd_report)

    p = sub.add_parser("status", help="per claim: verdict, controls, runs and steps done vs planned, compute, "
                                      "what is missing or out of date")
    p.add_argument("--claim", action="append", help="claim id (repeatable; default: every claim file)")
    p.add_argument("--budget", default="reduced", choices=BUDGET_NAMES)
    p.add_argument("--json", action="store_true", help="one JSON object per claim instead of the table")
    common(p)
    p.set_defaults(func=cmd_status)

    p = sub.add_parser("export", help="the committed runs as one tidy table (CSV or Parquet) for one's own analysis")
    p.add_argument("--claim", action="append", help="claim id (repeatable; default: every claim with results)")
    p.add_argument("--budget", default="reduced", choices=BUDGET_NAMES)
    p.add_argument("--output", help="file to write, .csv or .parquet (default: CSV on standard output)")
    common(p)
    p.set_defaults(func=cmd_export)

    p = sub.add_parser("random-score", help="a uniform-random policy's mean return (normalization minimum)")
    p.add_argument("task")
    p.add_argument("--episodes", type=int, default=100)
    p.add_argument("--seed", type=int, default=0)
    p.set_defaults(func=cmd_random_score)

    p = sub.add_parser("bench", help="training-loop throughput vs SB3 and CleanRL-style, update costs, overheads")
    p.add_argument("--steps", type=int, default=2000, help="timed env steps per loop run (default 2000)")
    p.add_argument("--warmup", type=int, default=1000, help="random steps first, untimed (default 1000)")
    p.add_argument("--repeats", type=int, default=3, help="interleaved repetitions (default 3)")
    p.add_argument("--threads", default="1,2", help="comma-separated thread counts (default 1,2)")
    p.add_argument("--update-repeats", type=int, default=50, help="timed updates per algorithm (default 50)")
    p.add_argument("--compile", action="store_true", help="also time the SAC update with torch.compile'd networks")
    p.add_argument("--output", default="results/bench", help="folder for bench.json, bench.md")
    p.set_defaults(func=cmd_bench)

    p = sub.add_parser("bench-parity", help="does SAC learn as well with bf16 matmuls as with fp32? (per seed)")
    p.add_argument("--seeds", type=int, default=3, help="seeds per precision (default 3)")
    p.add_argument("--steps", type=int, default=20000, help="env steps per run (default 20000)")
    p.add_argument("--jobs", type=int, default=2, help="runs side by side, one thread each (default 2)")
    p.add_argument("--output", default="results/bench", help="folder for parity.json, parity.md")
    p.set_defaults(func=cmd_bench_parity)
    return parser


def cmd_bench_parity(args: argparse.Namespace) -> int:
    from harness.bench.parity import PARITY_TABLE, run_parity

    path = run_parity(Path(args.output), args.seeds, args.steps, args.jobs)
    sys.stdout.write((path.parent / PARITY_TABLE).read_text(encoding="utf-8"))
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    from harness.spec.run_files import RunOutputError

    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] == ["bench-one"]:  # one measurement of `harness bench`, in its own process; its own parser
        from harness.bench.worker import main as bench_one

        return bench_one(argv[1:])
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except (ClaimError, RunOutputError) as error:
        print(error, file=sys.stderr)
        return BAD_INPUT
