"""A hardened YAML reader for claim files: no aliases, no duplicate keys, YAML 1.2 numbers, bounded nesting."""

from __future__ import annotations

import re
from typing import Any

import yaml


class ClaimLoader(yaml.SafeLoader):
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
ClaimLoader.add_implicit_resolver(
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


ClaimLoader.add_constructor("tag:yaml.org,2002:float", _construct_number)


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
    return yaml.load(text, Loader=ClaimLoader)  # noqa: S506 - a SafeLoader subclass
