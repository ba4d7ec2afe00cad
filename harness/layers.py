"""The harness's packages in layers, bottom first: a module may import its own layer and the layers below, never
one above (tests/test_architecture.py checks every import that runs; annotations under TYPE_CHECKING may name a
higher layer's types). The package root and this list are in no layer. README.md's layout is rendered from it.

Three spec registries name code of higher layers by `module:function` string, which no import check sees: the
algorithms' entry points (called by harness/run/runner.py), the statistic families' compute functions (called by
harness/analysis/aggregate.py) and the env ids' entry points (gymnasium imports them when a run makes an env).
Only those callers, all above the spec, resolve them."""

from __future__ import annotations

LAYERS: tuple[tuple[str, ...], ...] = (
    ("harness.statistics",),
    ("harness.spec",),
    ("harness.run", "harness.algorithms", "harness.envs", "harness.experiments"),
    ("harness.analysis",),
    ("harness.report",),
    ("harness.bench",),
    ("harness.pipeline",),
    ("harness.cli", "harness.__main__"),
)
OUTSIDE_LAYERS = ("harness", "harness.layers")


def layer_of(module: str) -> int | None:
    """The index in LAYERS of the layer `module` belongs to; None for the root and this list."""
    for level, packages in enumerate(LAYERS):
        if any(module == p or module.startswith(p + ".") for p in packages):
            return level
    return None
