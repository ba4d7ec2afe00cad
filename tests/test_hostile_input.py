"""Hostile claim files: hundreds of malformed documents, each one clean error (exit 2, no traceback), in
bounded time, with nothing written; YAML bombs refused before they expand; names that would escape results/."""

from __future__ import annotations

import copy
import io
import math
import time
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import harness.statistics.rank_interval  # noqa: F401  validate imports it (and scipy) lazily: time validation, not imports
from harness.cli import main
from tests.conftest import TINY_CLAIM, write_claim

SECONDS_PER_FILE = 3.0
TRIED = {"count": 0, "refused": 0}

# Values of every wrong (and some right) kind: the validator must say something clear about each.
HOSTILE_VALUES = st.one_of(
    st.none(), st.booleans(), st.integers(min_value=-(10**30), max_value=10**30),
    st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=50),
    st.text(alphabet=st.characters(min_codepoint=0x80, max_codepoint=0x10FFFF, blacklist_categories=("Cs",)),
            max_size=20),
    st.lists(st.integers(), max_size=5), st.dictionaries(st.text(max_size=5), st.integers(), max_size=3),
    st.just("../../etc/passwd"), st.just("/abs/path"), st.just(""), st.just("x" * 10_000),
)


def _paths(node, prefix=()):
    """Every location in a nested claim: (path, value)."""
    yield prefix, node
    if isinstance(node, dict):
        for key, value in node.items():
            yield from _paths(value, prefix + (key,))
    elif isinstance(node, list):
        for i, value in enumerate(node):
            yield from _paths(value, prefix + (i,))


LOCATIONS = [p for p, _ in _paths(TINY_CLAIM) if p]


def _set(data, path, value):
    node = data
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value


def _delete(data, path):
    node = data
    for key in path[:-1]:
        node = node[key]
    del node[path[-1]]


def _validate(tmp_path: Path, text: bytes | str) -> tuple[int, str, str]:
    path = tmp_path / "tiny.yaml"
    path.write_bytes(text if isinstance(text, bytes) else text.encode("utf-8", "surrogatepass"))
    out, err = io.StringIO(), io.StringIO()
    started = time.perf_counter()
    with redirect_stdout(out), redirect_stderr(err):
        code = main(["validate", str(path)])
    elapsed = time.perf_counter() - started
    TRIED["count"] += 1
    assert elapsed < SECONDS_PER_FILE, f"validation took {elapsed:.1f} s"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["tiny.yaml"], "validation wrote a file"
    return code, out.getvalue(), err.getvalue()


def _assert_clean_refusal(code: int, out: str, err: str, path_name: str = "tiny.yaml") -> None:
    assert code == 2, (code, out, err)
    TRIED["refused"] += 1
    assert "Traceback" not in err and err.strip(), err
    for line in err.strip().splitlines():
        assert line.split(": ", 1)[0].endswith(path_name), line


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(location=st.sampled_from(LOCATIONS), value=HOSTILE_VALUES, action=st.sampled_from(["set", "delete", "add"]))
def _mutated_claims_are_refused_cleanly_or_accepted(tmp_path: Path, location, value, action) -> None:
    data = copy.deepcopy(TINY_CLAIM)
    if action == "set":
        _set(data, location, value)
    elif action == "delete":
        _delete(data, location)
    else:  # an unknown key next to a real one
        parent = data
        for key in location[:-1]:
            parent = parent[key]
        if not isinstance(parent, dict):
            return
        parent["unexpected_key"] = value
    try:
        text = yaml.safe_dump(data, allow_unicode=True)
    except yaml.YAMLError:
        return
    code, out, err = _validate(tmp_path, text)
    if code == 0:  # the mutation happened to be valid (e.g. another number where a number goes)
        assert "ok" in out
    else:
        _assert_clean_refusal(code, out, err)


BILLION_LAUGHS = "\n".join(
    ["a: &a [lol, lol, lol, lol, lol, lol, lol, lol, lol]"]
    + [f"{chr(98 + i)}: &{chr(98 + i)} [{', '.join(['*' + chr(97 + i)] * 9)}]" for i in range(8)]
) + "\n"


@pytest.mark.parametrize("text", [
    BILLION_LAUGHS,
    "a: 1\n---\nb: 2\n",
    "--- !!python/object/apply:os.system ['echo pwned']\n",
    "!!python/object/new:os.system [echo pwned]\n",
    "[" * 50_000 + "]" * 50_000,
    "{" * 2000 + "}" * 2000,
    "a: [" + ", ".join(["1"] * 200_000) + "]\n",
    "x" * 2_000_000,
    b"\x00\x01\x02\xff\xfe binary \x89PNG\r\n\x1a\n",
    "\ufeff" + "id: tiny\n",
    "id: tiny\ttitle: tab\n",
    "? [complex, key]\n: value\n",
    "id: *undefined_alias\n",
    "42\n",
    "'just a string'\n",
    "~\n",
    "null\n",
    "- [nested, list]\n",
    "id: tiny\nid: tiny\n",
    "schema_version: .nan\n",
    "schema_version: .inf\n",
    "\n\n\n",
])
def test_hostile_documents_are_refused_cleanly(tmp_path: Path, text) -> None:
    code, out, err = _validate(tmp_path, text)
    _assert_clean_refusal(code, out, err)


def test_nothing_runs_nor_is_written_outside_results_for_hostile_names(tmp_path: Path, claim_data: dict) -> None:
    for hostile in ("../escape", "/absolute", "UPPER", "a/b", ".hidden", "x" * 65):
        data = copy.deepcopy(claim_data)
        data["id"] = hostile
        path = tmp_path / "claims" / "tiny.yaml"
        path.parent.mkdir(exist_ok=True)
        path.write_text(yaml.safe_dump(data))
        assert main(["validate", str(path)]) == 2
        code = main(["run", "--claims", str(tmp_path / "claims"), "--results", str(tmp_path / "results"),
                     "--claim", hostile, "--condition", "sac", "--task", "invertedpendulum-v5", "--seed", "0",
                     "--budget", "smoke"])
        assert code == 2
    for condition in ("../up", "Sac", "with.dot"):
        data = copy.deepcopy(claim_data)
        data["experiment"]["conditions"] = {condition: data["experiment"]["conditions"]["sac"]}
        data["verdict"].pop("compare")
        data["verdict"]["supported_if"] = data["verdict"]["contradicted_if"] = "iqm.x.point > 0"
        assert main(["validate", str(write_claim(tmp_path / "c2", data, name="tiny"))]) == 2
    written = {p.relative_to(tmp_path).parts[0] for p in tmp_path.rglob("*") if p.is_file()}
    assert written <= {"claims", "c2"}, written


def test_mutated_claims_are_refused_cleanly_or_accepted(tmp_path: Path, tmp_path_factory) -> None:
    # The property test and its count in one test: test workers (pytest-xdist) may split a module's tests.
    # The first valid file pays the validator's cold start (lazy imports, the design-rate simulation's first
    # call: 6.7 s here once); SECONDS_PER_FILE bounds what a file's content costs, so warm up untimed first.
    with redirect_stdout(io.StringIO()), redirect_stderr(io.StringIO()):
        assert main(["validate", str(write_claim(tmp_path_factory.mktemp("warm-up"), copy.deepcopy(TINY_CLAIM)))]) == 0
    before = TRIED["count"]
    _mutated_claims_are_refused_cleanly_or_accepted(tmp_path=tmp_path)
    tried = TRIED["count"] - before
    assert tried >= 250, tried  # hundreds were really tried (of 300 examples, an "add" under a list validates nothing)
    print(f"malformed claims: {tried} tried, {TRIED['refused']} refused cleanly, the rest valid mutations")


def test_yaml_is_never_evaluated() -> None:
    from harness.spec.claims import parse_yaml

    with pytest.raises(yaml.YAMLError):
        parse_yaml("!!python/object/apply:os.system ['true']")
    assert math.isnan(parse_yaml("x: .nan")["x"])  # YAML's own NaN is data; the schema refuses it
