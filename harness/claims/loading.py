"""Reading claim files: a safe YAML loader, validation, and errors that name the file and the field."""

from __future__ import annotations

import difflib
import re
from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel, ValidationError
from pydantic_core import ErrorDetails

from harness.algorithms import ALGORITHMS
from harness.claims.schema import (
    _CONDITION_MODELS, Amendment, Budget, Budgets, Claim, Compare, Control, Experiment, Metric, Normalization,
    PaperResult, Source, VerdictRules,
)
from harness.validation import FieldError

MAX_CLAIM_BYTES = 128_000  # a claim is a few kB; a big file is refused before YAML sees it


class ClaimError(Exception):
    """A claim file that cannot be used; `str()` is one line per problem: `file: field.path: message`."""

    def __init__(self, path: Path | str, problems: list[tuple[str, str]]):
        self.path = str(path)
        self.problems = problems
        super().__init__("\n".join(_one_line(f"{self.path}: {field}: {message}" if field else f"{self.path}: {message}")
                                   for field, message in problems))


def _one_line(text: str) -> str:
    """Control characters (a key may hold any) escaped, so each problem stays one line of the message."""
    return "".join(c if c.isprintable() or c == " " else c.encode("unicode_escape").decode("ascii") for c in text)



class _ClaimLoader(yaml.SafeLoader):
    """SafeLoader that also rejects aliases (no 'billion laughs') and duplicate keys, and reads 1e-3 as a float."""

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()
            raise yaml.MarkedYAMLError(None, None, "YAML aliases are not allowed in claim files", event.start_mark)
        return super().compose_node(parent, index)

    def construct_mapping(self, node, deep=False):
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            if isinstance(key, (list, dict)):
                raise yaml.MarkedYAMLError(None, None, "mapping keys must be plain values", key_node.start_mark)
            if key in seen:
                raise yaml.MarkedYAMLError(None, None, f"duplicate key {key!r}", key_node.start_mark)
            seen.add(key)
        return super().construct_mapping(node, deep=deep)


# YAML 1.1 (PyYAML's default) reads `1e-3` as a string; claims use YAML 1.2 numbers.
_ClaimLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:\d[\d_]*)?(?:\.\d*)?[eE][-+]?\d+$"),
    list("-+0123456789."),
)


def _construct_number(loader: yaml.SafeLoader, node: yaml.ScalarNode) -> float | int:
    """A float, except that a whole number written with an exponent (`1e6`, `1.5e3`) is that integer, so counts
    such as steps can be written so; `3.0` stays a float, and a float field takes the integer as its value."""
    value = loader.construct_yaml_float(node)
    if "e" in node.value.lower() and value.is_integer() and abs(value) <= 2**53:
        return int(value)
    return value


_ClaimLoader.add_constructor("tag:yaml.org,2002:float", _construct_number)


MAX_FLOW_DEPTH = 64


def _flow_depth(text: str) -> int:
    """Deepest nesting of [ and { outside quoted scalars. PyYAML's pure-Python parser takes seconds on tens of
    thousands of nested brackets before its recursion limit stops it, so such files are refused first."""
    depth = deepest = 0
    quote = ""
    previous = ""
    for char in text:
        if char == "\n":
            quote = ""  # an apostrophe in a plain scalar ("the paper's") must not hide the lines after it
        elif quote:
            if char == quote and not (quote == '"' and previous == "\\"):
                quote = ""
        elif char in "'\"":
            quote = char
        elif char in "[{":
            depth += 1
            deepest = max(deepest, depth)
        elif char in "]}":
            depth = max(depth - 1, 0)
        previous = char
    return deepest


def parse_yaml(text: str) -> Any:
    if _flow_depth(text) > MAX_FLOW_DEPTH:
        raise yaml.YAMLError(f"nested more than {MAX_FLOW_DEPTH} levels deep")
    return yaml.load(text, Loader=_ClaimLoader)  # noqa: S506 - a SafeLoader subclass


_MESSAGES = {
    "missing": "required field missing",
    "int_type": "must be an integer",
    "int_parsing": "must be an integer",
    "int_from_float": "must be an integer",
    "float_type": "must be a number",
    "float_parsing": "must be a number",
    "finite_number": "must be a finite number",
    "string_type": "must be a string",
    "bool_type": "must be true or false",
    "list_type": "must be a list",
    "tuple_type": "must be a list",
    "dict_type": "must be a mapping",
    "model_type": "must be a mapping",
    "model_attributes_type": "must be a mapping",
    "none_required": "must be null",
}


def _known_keys() -> set[str]:
    keys: set[str] = set()
    models: list[type[BaseModel]] = [Claim, *_CONDITION_MODELS]
    models += [a.hyperparameters for a in ALGORITHMS.values()]
    for model in models:
        keys |= set(model.model_fields)
    for model in (Source, PaperResult, Experiment, Normalization, Metric, Budget, Budgets, Compare, VerdictRules,
                  Control, Amendment):
        keys |= set(model.model_fields)
    return keys


def _message(error: ErrorDetails) -> str:
    kind, ctx = error["type"], error.get("ctx", {})
    if kind in _MESSAGES:
        return _MESSAGES[kind]
    if kind == "extra_forbidden":
        key = str(error["loc"][-1]) if error["loc"] else ""
        close = difflib.get_close_matches(key, sorted(_known_keys()), n=1)
        return "unknown key" + (f" (did you mean {close[0]!r}?)" if close else "")
    if kind in ("greater_than_equal", "greater_than", "less_than_equal", "less_than"):
        symbol = {"greater_than_equal": "≥", "greater_than": ">", "less_than_equal": "≤", "less_than": "<"}[kind]
        bound = next(iter(ctx.values()))
        return f"must be {symbol} {bound}"
    if kind in ("too_short", "too_long"):
        return error["msg"].replace("List", "list").replace("Dictionary", "mapping")
    if kind == "literal_error":
        return f"must be {ctx.get('expected')}"
    if kind == "union_tag_invalid":
        return f"unknown algorithm {ctx.get('tag')!r} (known: {', '.join(sorted(ALGORITHMS))})"
    if kind == "union_tag_not_found":
        return "required field missing: algorithm"
    if kind == "string_pattern_mismatch":
        return "must match [a-z0-9][a-z0-9._-]* (it becomes a path component)"
    if kind == "string_too_long":
        return f"must be at most {ctx.get('max_length')} characters"
    if kind == "string_too_short":
        return "must not be empty"
    if kind == "value_error":
        original = ctx.get("error")
        return original.message if isinstance(original, FieldError) else str(original)
    return error["msg"]


def _describe(error: ErrorDetails, data: Any) -> tuple[str, str]:
    """(field path, message) for one pydantic error, with the path walked through the user's own data.

    pydantic's locations include union-member labels (`int`, `dict[str,int]`, an algorithm tag) that are not in
    the file; a location element is kept only if it indexes into the data (or names the missing key).
    """
    parts: list[str] = []
    node = data
    loc = list(error["loc"])
    for position, element in enumerate(loc):
        last = position == len(loc) - 1
        if isinstance(node, dict) and element in node:
            node = node[element]
        elif isinstance(node, list) and isinstance(element, int) and 0 <= element < len(node):
            node = node[element]
        elif last and error["type"] == "missing":
            pass
        else:
            continue
        parts.append(f"[{element}]" if isinstance(element, int) else ("." if parts else "") + str(element))
    original = error.get("ctx", {}).get("error")
    if isinstance(original, FieldError):  # a cross-field check: its field is relative to where it was raised
        parts.append(("." if parts else "") + original.field)
    return "".join(parts), _message(error)


def _problems(error: ValidationError, data: Any) -> list[tuple[str, str]]:
    merged: dict[str, list[str]] = {}
    for item in error.errors():
        field, message = _describe(item, data)
        if message not in merged.setdefault(field, []):
            merged[field].append(message)
    return [(field, " or ".join(messages)) for field, messages in merged.items()]


def validate_claim_data(data: Any, path: Path | str = "<claim>") -> Claim:
    if data is None:
        raise ClaimError(path, [("", "the file is empty")])
    if not isinstance(data, dict):
        raise ClaimError(path, [("", f"the file must be a YAML mapping of fields, found a {type(data).__name__}")])
    try:
        return Claim.model_validate(data)
    except ValidationError as error:
        raise ClaimError(path, _problems(error, data)) from None
    except RecursionError:
        raise ClaimError(path, [("", "nested too deeply")]) from None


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
