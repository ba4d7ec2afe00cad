"""The on-disk contract of a run directory (curve.csv, timing.csv, summary.json, manifest.json). No torch.

A run directory exists only when complete (it is renamed into place), so readers can trust presence; they still
validate every file and name the file in any error.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import math
import os
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any, Sequence

from pydantic import BaseModel, ConfigDict, Field, ValidationError

if TYPE_CHECKING:
    from harness.spec.tasks import TableScalar, TableSpec

RUN_SCHEMA_VERSION = 2
CURVE_FILE, TIMING_FILE, SUMMARY_FILE, MANIFEST_FILE = "curve.csv", "timing.csv", "summary.json", "manifest.json"
CHECKSUM_FILE = "SHA256SUMS"
# Not the run's: the checksum list itself, and the marker Snakemake adds to every directory() output it finishes.
UNSEALED_FILES = frozenset({CHECKSUM_FILE, ".snakemake_timestamp"})
CURVE_COLUMNS = ("step", "return_mean", "return_std", "episode_length_mean")
TIMING_COLUMNS = ("step", "wall_time_s")


class RunOutputError(Exception):
    """A run directory that is missing, incomplete or fails its schema; the message starts with the path."""


@dataclass(frozen=True)
class CurvePoint:
    """One evaluation: deterministic given (claim, budget, seed, machine, threads)."""

    step: int
    return_mean: float
    return_std: float
    episode_length_mean: float


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class MetricValue(_Strict):
    name: str
    value: float


class Summary(_Strict):
    """Final metrics of one run. Deterministic: no wall-clock values (those live in the manifest)."""

    schema_version: int = RUN_SCHEMA_VERSION
    claim: str
    condition: str
    task: str
    seed: int = Field(ge=0)
    budget: str
    config_hash: str
    steps: int = Field(ge=0, description="Env steps trained (0 for studies without an environment).")
    evaluations: int = Field(ge=0, description="Rows of curve.csv (0: the run has no learning curve).")
    metric: MetricValue
    scalars: dict[str, float] = Field(description="Every per-run value the claim's kind reports, metric included.")


class Manifest(_Strict):
    """How the run was produced: provenance, resolved configuration, machine, wall time."""

    schema_version: int = RUN_SCHEMA_VERSION
    claim: str
    condition: str
    algorithm: str
    task: str
    env_kwargs: dict[str, Any]
    seed: int
    budget: str
    config_hash: str
    config: dict[str, Any]
    hyperparameters: dict[str, Any]
    git_sha: str
    git_dirty: bool | None
    versions: dict[str, str]
    host: dict[str, Any]
    threads: int
    device: str
    matmul_precision: str = "highest"  # harness.run.seeding.MATMUL_PRECISIONS; older manifests had only fp32
    started_at: str
    finished_at: str
    wall_time_s: float = Field(ge=0)
    steps_per_second: float = Field(ge=0)
    resumed_from_step: int | None
    startup_seconds: float | None = Field(default=None, ge=0)  # process start to the first env step
    command: list[str]


def dumps_json(data: Any) -> str:
    """Canonical JSON: sorted keys, fixed indentation, trailing newline — same data, same bytes."""
    return json.dumps(data, sort_keys=True, indent=2, ensure_ascii=False, allow_nan=False) + "\n"


def write_bytes_atomic(path: Path, payload: bytes) -> None:
    """Write to a temporary file beside it, fsync, rename: a reader (or a resumed run) never sees half a file."""
    tmp = path.with_name(f".{path.name}.tmp")
    with open(tmp, "wb") as handle:
        handle.write(payload)
        handle.flush()
        os.fsync(handle.fileno())
    os.replace(tmp, path)


def write_text_atomic(path: Path, text: str) -> None:
    """write_bytes_atomic of the UTF-8 text, newlines as given."""
    write_bytes_atomic(path, text.encode("utf-8"))


def _format(value: float | int) -> str:
    return str(value) if isinstance(value, int) else repr(float(value))


def curve_csv(points: list[CurvePoint]) -> str:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(CURVE_COLUMNS)
    for p in points:
        writer.writerow([_format(p.step), _format(p.return_mean), _format(p.return_std),
                         _format(p.episode_length_mean)])
    return buffer.getvalue()


def timing_csv(rows: list[tuple[int, float]]) -> str:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(TIMING_COLUMNS)
    for step, wall in rows:
        writer.writerow([step, f"{wall:.3f}"])
    return buffer.getvalue()


def read_curve(path: Path) -> list[CurvePoint]:
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise RunOutputError(f"{path}: cannot read ({error})") from None
    rows = list(csv.reader(io.StringIO(text)))
    if not rows or tuple(rows[0]) != CURVE_COLUMNS:
        raise RunOutputError(f"{path}: header must be {','.join(CURVE_COLUMNS)}")
    points: list[CurvePoint] = []
    for line_number, row in enumerate(rows[1:], start=2):
        try:
            step, mean, std, length = row
            point = CurvePoint(int(step), float(mean), float(std), float(length))
        except ValueError:
            raise RunOutputError(f"{path}: line {line_number}: expected 4 numbers, found {row!r}") from None
        if not all(math.isfinite(v) for v in (point.return_mean, point.return_std, point.episode_length_mean)):
            raise RunOutputError(f"{path}: line {line_number}: non-finite value")
        if points and point.step <= points[-1].step:
            raise RunOutputError(f"{path}: line {line_number}: steps must increase")
        points.append(point)
    if not points:
        raise RunOutputError(f"{path}: no evaluations")
    return points


def _read_model(path: Path, model: type[BaseModel]) -> Any:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise RunOutputError(f"{path}: missing") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
        raise RunOutputError(f"{path}: not valid JSON ({error})") from None
    try:
        return model.model_validate(data)
    except ValidationError as error:
        raise RunOutputError(f"{path}: {first_problem(error)}") from None


def first_problem(error: ValidationError) -> str:
    """pydantic's first error in a file the harness wrote, as one line: `field.path: message`."""
    first = error.errors()[0]
    field = ".".join(str(p) for p in first["loc"])
    return f"{field}: {' '.join(first['msg'].split())}"


def read_summary(path: Path) -> Summary:
    return _read_model(path, Summary)


def read_manifest(path: Path) -> Manifest:
    return _read_model(path, Manifest)


@dataclass(frozen=True)
class RunRecord:
    path: Path
    summary: Summary
    manifest: Manifest
    curve: list[CurvePoint]


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def write_run_files(folder: Path, summary: Summary, manifest: Manifest, curve: list[CurvePoint],
                    timing: list[tuple[int, float]] | None = None) -> None:
    """A run's own files, each written atomically: its curve (and timing) if it trained, summary and manifest.
    The caller seals the folder with write_checksums once nothing else is left to add or remove."""
    if curve:
        write_text_atomic(folder / CURVE_FILE, curve_csv(curve))
    if curve and timing is not None:
        write_text_atomic(folder / TIMING_FILE, timing_csv(timing))
    write_text_atomic(folder / SUMMARY_FILE, dumps_json(summary.model_dump(mode="json")))
    write_text_atomic(folder / MANIFEST_FILE, dumps_json(manifest.model_dump(mode="json")))


def write_checksums(run_dir: Path) -> None:
    """SHA256SUMS over every file of a run directory (sha256sum's format), written last."""
    lines = [f"{_sha256(p)}  {p.name}\n" for p in sorted(run_dir.iterdir()) if p.is_file() and p.name != CHECKSUM_FILE]
    write_text_atomic(run_dir / CHECKSUM_FILE, "".join(lines))


UNPUBLISHED_SUFFIX = ".pt"
"""Checkpoints, replays, snapshots and final states: sealed like every file, but left out of published results
(.gitignore), so a listed one may be absent; one that is present must still match."""


def verify_checksums(run_dir: Path) -> None:
    """Every file listed in SHA256SUMS exists (an unpublished .pt may be absent) and matches; nothing unlisted
    is there."""
    path = run_dir / CHECKSUM_FILE
    try:
        # dict() takes any two-item iterables (a line without the separator raises ValueError); typeshed wants tuples.
        listed: dict[str, str] = dict(
            reversed(line.split("  ", 1))  # type: ignore[misc]
            for line in path.read_text(encoding="utf-8").splitlines())
    except FileNotFoundError:
        raise RunOutputError(f"{path}: missing (the run directory is incomplete or not the harness's)") from None
    except (OSError, UnicodeDecodeError, ValueError) as error:
        raise RunOutputError(f"{path}: unreadable ({error})") from None
    present = {p.name for p in run_dir.iterdir() if p.is_file() and p.name not in UNSEALED_FILES}
    unpublished = {name for name in set(listed) - present if name.endswith(UNPUBLISHED_SUFFIX)}
    if present != set(listed) - unpublished:
        odd = sorted(present ^ (set(listed) - unpublished))
        raise RunOutputError(f"{run_dir}: files {odd} are not as SHA256SUMS lists them")
    for name, digest in sorted(listed.items()):
        if name in present and _sha256(run_dir / name) != digest:
            raise RunOutputError(f"{run_dir / name}: checksum mismatch (the file changed after the run)")


def unpublished_absent(run_dir: Path) -> list[str]:
    """The files SHA256SUMS lists that are not in the folder (after verify_checksums: unpublished .pt files only)."""
    listed = [line.split("  ", 1)[1] for line in (run_dir / CHECKSUM_FILE).read_text(encoding="utf-8").splitlines()]
    return sorted(name for name in listed if not (run_dir / name).is_file())


def read_run(run_dir: Path) -> RunRecord:
    """Load and cross-check one finished run directory."""
    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        raise RunOutputError(f"{run_dir}: run directory missing")
    verify_checksums(run_dir)
    for name in (SUMMARY_FILE, MANIFEST_FILE):
        if not (run_dir / name).is_file():
            raise RunOutputError(f"{run_dir / name}: missing")
    summary = read_summary(run_dir / SUMMARY_FILE)
    manifest = read_manifest(run_dir / MANIFEST_FILE)
    if summary.schema_version != RUN_SCHEMA_VERSION:
        raise RunOutputError(f"{run_dir / SUMMARY_FILE}: schema_version {summary.schema_version}, this harness reads "
                             f"{RUN_SCHEMA_VERSION} (rerun it)")
    curve = read_curve(run_dir / CURVE_FILE) if summary.evaluations else []
    if summary.config_hash != manifest.config_hash:
        raise RunOutputError(f"{run_dir}: summary.json and manifest.json disagree on config_hash")
    if len(curve) != summary.evaluations:
        raise RunOutputError(f"{run_dir}: curve.csv has {len(curve)} evaluations, summary.json says {summary.evaluations}")
    if summary.scalars.get(summary.metric.name) != summary.metric.value:
        raise RunOutputError(f"{run_dir / SUMMARY_FILE}: metric {summary.metric.name!r} disagrees with its scalar")
    return RunRecord(run_dir, summary, manifest, curve)


def table_csv(columns: tuple[str, ...], rows: Sequence[tuple[object, ...]]) -> str:
    """A per-run table as CSV text; floats as repr, so the same run gives the same bytes."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(columns)
    writer.writerows([repr(float(v)) if isinstance(v, float) else v for v in row] for row in rows)
    return buffer.getvalue()


def with_table_scalars(record: RunRecord, scalars: Sequence[TableScalar], tables: Sequence[TableSpec]) -> RunRecord:
    """The record with each of `scalars` added to its summary's scalars, read off the run's own table."""
    if not scalars:
        return record
    specs = {table.name: table for table in tables}
    added = dict(record.summary.scalars)
    for scalar in scalars:
        spec = specs[scalar.table]
        path = record.path / spec.file_name
        rows = read_table(record.path, spec)
        if not rows:
            raise RunOutputError(f"{path}: no rows (the scalar {scalar.name} reads its {scalar.row} row)")
        value = rows[0 if scalar.row == "first" else -1][scalar.column]
        assert isinstance(value, float)  # read_table parses value columns as floats
        added[scalar.name] = value
    return replace(record, summary=record.summary.model_copy(update={"scalars": added}))


def read_table(folder: Path, spec: TableSpec) -> list[dict[str, object]]:
    """A run's table as `spec` declares it: key columns kept as text, value columns as finite floats; names the
    file in errors."""
    path, keys, values = folder / spec.file_name, spec.keys, spec.values
    try:
        rows = list(csv.DictReader(io.StringIO(path.read_text(encoding="utf-8"))))
    except FileNotFoundError:
        raise RunOutputError(f"{path}: missing") from None
    except (OSError, UnicodeDecodeError, csv.Error) as error:
        raise RunOutputError(f"{path}: cannot read ({error})") from None
    parsed = []
    for line_number, row in enumerate(rows, start=2):
        if set(row) != set(keys) | set(values):
            raise RunOutputError(f"{path}: columns must be {', '.join(keys + values)}")
        try:
            numbers = {v: float(row[v]) for v in values}
        except (TypeError, ValueError):
            raise RunOutputError(f"{path}: line {line_number}: a value is not a number") from None
        if not all(math.isfinite(x) for x in numbers.values()):
            raise RunOutputError(f"{path}: line {line_number}: non-finite value")
        parsed.append({**{k: row[k] for k in keys}, **numbers})
    return parsed
