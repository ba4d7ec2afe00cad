"""The claim format as JSON Schema and as the Markdown field reference in claims/README.md."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from harness.spec.claims import Claim

REFERENCE_BEGIN = "<!-- BEGIN GENERATED FIELD REFERENCE (harness schema --markdown) -->"
REFERENCE_END = "<!-- END GENERATED FIELD REFERENCE -->"


def claim_json_schema() -> dict[str, Any]:
    schema = Claim.model_json_schema()
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    schema["title"] = "Claim"
    return schema


def _type_of(prop: dict[str, Any], defs: dict[str, Any]) -> str:
    if "$ref" in prop:
        return prop["$ref"].split("/")[-1]
    if "const" in prop:
        return repr(prop["const"])
    if "enum" in prop:
        return " | ".join(repr(v) for v in prop["enum"])
    for key in ("anyOf", "oneOf"):
        if key in prop:
            return " | ".join(_type_of(p, defs) for p in prop[key])
    kind = prop.get("type", "any")
    if kind == "array":
        items = prop.get("items") or prop.get("prefixItems") or {}
        if isinstance(items, list):
            return "[" + ", ".join(_type_of(i, defs) for i in items) + "]"
        return f"list[{_type_of(items, defs)}]"
    if kind == "object" and "additionalProperties" in prop and isinstance(prop["additionalProperties"], dict):
        return f"mapping[str, {_type_of(prop['additionalProperties'], defs)}]"
    return str(kind)


def _cell(text: Any) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def _table(name: str, model: dict[str, Any], defs: dict[str, Any]) -> list[str]:
    required = set(model.get("required", []))
    lines = [f"### `{name}`", ""]
    if model.get("description"):
        lines += [_cell(model["description"]), ""]
    lines += ["| field | type | required | default | description |", "|---|---|---|---|---|"]
    for field, prop in model.get("properties", {}).items():
        default = "" if field in required else f"`{prop['default']!r}`" if "default" in prop else ""
        lines.append(
            f"| `{field}` | {_cell(_type_of(prop, defs))} | {'yes' if field in required else 'no'} | "
            f"{_cell(default)} | {_cell(prop.get('description', ''))} |"
        )
    return lines + [""]


def claim_markdown_reference() -> str:
    schema = claim_json_schema()
    defs = schema.get("$defs", {})
    lines = [REFERENCE_BEGIN, ""] + _table("Claim", schema, defs)
    for name in sorted(defs):
        lines += _table(name, defs[name], defs)
    return "\n".join(lines + [REFERENCE_END]) + "\n"


def update_readme_reference(path: Path) -> None:
    """Replace the generated field reference between the markers of a README (claims/README.md)."""
    text = path.read_text(encoding="utf-8")
    start, end = text.index(REFERENCE_BEGIN), text.index(REFERENCE_END) + len(REFERENCE_END)
    path.write_text(text[:start] + claim_markdown_reference().rstrip("\n") + text[end:], encoding="utf-8")
