"""Claim errors that name the file and the field, one line each, and pydantic's errors translated into them."""

from __future__ import annotations

import difflib
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ValidationError
from pydantic_core import ErrorDetails

from harness.spec.algorithms import ALGORITHMS
from harness.spec.claims.schema import (
    _CONDITION_MODELS, Amendment, Budget, Budgets, Claim, Compare, Control, Experiment, Metric, Normalization,
    PaperResult, PaperValue, Source, VerdictRules,
)
from harness.spec.field_error import FieldError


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
    for model in (Source, PaperResult, PaperValue, Experiment, Normalization, Metric, Budget, Budgets, Compare,
                  VerdictRules, Control, Amendment):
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


def describe_error(error: ErrorDetails, data: Any) -> tuple[str, str]:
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


def problems_of(error: ValidationError, data: Any) -> list[tuple[str, str]]:
    merged: dict[str, list[str]] = {}
    for item in error.errors():
        field, message = describe_error(item, data)
        if message not in merged.setdefault(field, []):
            merged[field].append(message)
    return [(field, " or ".join(messages)) for field, messages in merged.items()]
