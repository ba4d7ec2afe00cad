"""Reading claim files: parse (yaml_loader), validate each field (schema), then across fields (consistency);
every failure is a ClaimError naming the file and the field (errors)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml
from pydantic import ValidationError

from harness.spec.claims.consistency import check_consistency
from harness.spec.claims.errors import ClaimError, problems_of
from harness.spec.claims.schema import Claim
from harness.spec.claims.yaml_loader import parse_yaml
from harness.spec.field_error import FieldError

MAX_CLAIM_BYTES = 128_000  # a claim is a few kB; a big file is refused before YAML sees it


def validate_claim_data(data: Any, path: Path | str = "<claim>") -> Claim:
    if data is None:
        raise ClaimError(path, [("", "the file is empty")])
    if not isinstance(data, dict):
        raise ClaimError(path, [("", f"the file must be a YAML mapping of fields, found a {type(data).__name__}")])
    try:
        claim = Claim.model_validate(data)
    except ValidationError as error:
        raise ClaimError(path, problems_of(error, data)) from None
    except RecursionError:
        raise ClaimError(path, [("", "nested too deeply")]) from None
    try:  # the checks across fields, once every field is valid on its own
        check_consistency(claim)
    except FieldError as error:
        raise ClaimError(path, [(error.field, error.message)]) from None
    return claim


def load_claim(path: Path | str) -> Claim:
    """Read, parse and validate one claim file; every failure is a ClaimError naming the file and field."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as error:
        raise ClaimError(path, [("", f"cannot read the file ({error.strerror})")]) from None
    if len(raw) > MAX_CLAIM_BYTES:
        raise ClaimError(path, [("", f"the file is larger than {MAX_CLAIM_BYTES} bytes")])
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise ClaimError(path, [("", "not UTF-8 text")]) from None
    try:
        data = parse_yaml(text)
    except RecursionError:
        raise ClaimError(path, [("", "not valid YAML: nested too deeply")]) from None
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        where = f" (line {mark.line + 1}, column {mark.column + 1})" if mark is not None else ""
        problem = getattr(error, "problem", None) or str(error).splitlines()[0]
        if "'\\t'" in problem:  # PyYAML's "found character '\t' that cannot start any token"
            problem = "a tab character; YAML indents with spaces only"
        raise ClaimError(path, [("", f"not valid YAML: {problem}{where}")]) from None
    claim = validate_claim_data(data, path)
    if claim.id != path.stem:
        raise ClaimError(path, [("id", f"{claim.id!r} must equal the file name {path.stem!r}")])
    return claim


def claim_paths(claims_dir: Path | str) -> list[Path]:
    return sorted(Path(claims_dir).glob("*.yaml"))


def load_claims(claims_dir: Path | str, ids: list[str] | None = None) -> dict[str, Claim]:
    """Every claim in a folder (or the selected ids), validated; unknown ids are an error."""
    paths = {p.stem: p for p in claim_paths(claims_dir)}
    if ids:
        unknown = [i for i in ids if i not in paths]
        if unknown:
            raise ClaimError(claims_dir, [("", f"no claim file for id {unknown[0]!r} (known: {', '.join(paths)})")])
        paths = {i: paths[i] for i in ids}
    return {claim_id: load_claim(path) for claim_id, path in paths.items()}
