"""The JSON Schema equals the language's key tables and the shipped file; diagrams render."""

import json
import shutil
from pathlib import Path

import pytest

from proactive_hri import statecharts
from proactive_hri.runtime.control.vocabulary import ROBOT_VOCABULARY
from proactive_hri.statecharts.language import CHART_KEYS, STATE_KEYS, TRANSITION_KEYS
from proactive_hri.statecharts.schema import SCHEMA_PATH, schema, schema_text

BEHAVIOURS = Path(__file__).resolve().parents[2] / "behaviours"


def test_schema_keys_equal_the_loaders_key_tables():
    s = schema()
    assert set(s["properties"]) == set(CHART_KEYS)
    assert set(s["definitions"]["state"]["properties"]) == set(STATE_KEYS)
    assert set(s["definitions"]["transition"]["properties"]) == set(TRANSITION_KEYS)
    assert s["additionalProperties"] is False and s["definitions"]["state"]["additionalProperties"] is False


def test_shipped_schema_is_current():
    assert SCHEMA_PATH.read_text() == schema_text(), "regenerate: proactive schema -o statecharts/schema.json"


def test_cli_schema_writes_it(tmp_path):
    assert statecharts.cli_schema(tmp_path / "s.json") == 0
    assert json.loads((tmp_path / "s.json").read_text()) == schema()


def test_behaviours_validate_against_the_schema():
    jsonschema = pytest.importorskip("jsonschema", reason="jsonschema is not installed")
    import yaml

    for path in BEHAVIOURS.glob("*.yaml"):
        if not path.name.endswith(".props.yaml"):  # properties files have their own schema (proactive verify)
            jsonschema.validate(yaml.safe_load(path.read_text()), schema())


def test_behaviours_carry_the_schema_modeline():
    for name in ("kcg", "follower", "hard", "soft"):
        first = (BEHAVIOURS / f"{name}.yaml").read_text().splitlines()[0]
        assert first == "# yaml-language-server: $schema=../statecharts/schema.json"


@pytest.fixture(scope="module")
def soft():
    return statecharts.compile(statecharts.load(BEHAVIOURS / "soft.yaml", require_bound=False), ROBOT_VOCABULARY)


def test_mermaid_has_nesting_guards_timers_and_finals(soft):
    text = statecharts.mermaid(soft)
    assert text.splitlines()[1] == "stateDiagram-v2"
    assert "state s_follow__commit {" in text  # an include inside an include
    assert "s_negotiate --> s_ahg : when stretch #gt#59; F_C" not in text  # escaping is applied once
    assert "s_negotiate --> s_ahg : when stretch #gt; F_C" in text
    assert "s_ahg__disagreement --> s_follow : after ahg_patience s, when conflict" in text
    assert "s_abort --> [*]" in text


def test_dot_has_clusters_and_compound_edges(soft):
    text = statecharts.dot(soft)
    assert 'subgraph "cluster_s_ahg"' in text and "compound=true" in text
    assert '"a_negotiate" -> "s_abort" [ltail="cluster_s_negotiate", label="when stretch > F_abort"];' in text
    assert text.count("{") == text.count("}")


def test_cli_diagram_text_formats(tmp_path, capsys):
    assert statecharts.cli_diagram(BEHAVIOURS / "hard.yaml", "mermaid", None, ROBOT_VOCABULARY) == 0
    assert capsys.readouterr().out.startswith("%% hard")
    assert statecharts.cli_diagram(BEHAVIOURS / "hard.yaml", "dot", tmp_path / "h.dot", ROBOT_VOCABULARY) == 0
    assert (tmp_path / "h.dot").read_text().startswith('digraph "hard"')
    assert statecharts.cli_diagram(BEHAVIOURS / "hard.yaml", "gif", None, ROBOT_VOCABULARY) == 2


@pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz `dot` is not installed")
@pytest.mark.parametrize("fmt, magic", [("svg", b"<?xml"), ("png", b"\x89PNG")])
def test_cli_diagram_graphviz_formats(tmp_path, fmt, magic):
    out = tmp_path / f"soft.{fmt}"
    assert statecharts.cli_diagram(BEHAVIOURS / "soft.yaml", fmt, out, ROBOT_VOCABULARY) == 0
    assert out.read_bytes().startswith(magic)


def test_cli_diagram_reports_spec_errors(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("statechart: bad\ninitial: a\nstates:\n  a: {transitions: [{to: b}]}\n")
    assert statecharts.cli_diagram(bad, "mermaid", None, ROBOT_VOCABULARY) == 2
    assert capsys.readouterr().err.startswith(f"{bad}:4:22: unknown target state 'b'")
