"""`source:` in the language: the three forms load as metadata, anything else is one located error,
and a chart compiles to the same machine with its sources as without them."""

from __future__ import annotations

import textwrap
from pathlib import Path

import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from proactive_hri import statecharts
from proactive_hri.runtime.control.vocabulary import ROBOT_VOCABULARY
from proactive_hri.statecharts import SpecError
from proactive_hri.config import provenance
from proactive_hri.statecharts.language import PARAMETER_KEYS
from proactive_hri.statecharts.schema import schema
from proactive_hri.config.source import Where

from .conftest import VOCAB

BEHAVIOURS = Path(__file__).resolve().parents[2] / "behaviours"
CHARTS = ("common", "kcg", "follower", "hard", "soft")

SOURCED = """\
statechart: c
parameters:
  hold:
    value: 0.5          # s
    source: {paper: "The value for T_transient is chosen to be 0.2 seconds", section: Robot Action Force}
  odds: {value: {weak: 0.5, strong: 0.5}, source: {literature: "Fitts 1954"}}
  plain: 2.0
initial: a
states:
  a:
    source: {assumption: "a state may say where its rule comes from"}
    enter: [pick(odds)]
    transitions:
      - {to: b, after: hold, source: {assumption: "chosen: half a second"}}
  b: {final: true}
"""


def load(text: str, **kw):
    return statecharts.loads(textwrap.dedent(text), "c.yaml", require_bound=False, **kw)


def test_the_three_forms_are_read_as_metadata_beside_the_values():
    spec = load(SOURCED)
    hold, odds, plain = (spec.params[n] for n in ("hold", "odds", "plain"))
    assert (hold.value, odds.value, plain.value) == (0.5, {"weak": 0.5, "strong": 0.5}, 2.0)
    assert (hold.source.cls, hold.source.section) == ("paper", "Robot Action Force")
    assert odds.source.cls == "literature" and odds.source.text == "Fitts 1954" and plain.source is None
    assert hold.comment == "s"  # a declaration's unit comment is read off its value's line
    assert spec.states["a"].transitions[0].source.text == "chosen: half a second"
    assert spec.states["a"].source.cls == "assumption"
    assert str(hold.source) == '"The value for T_transient is chosen to be 0.2 seconds" (Robot Action Force)'
    assert hold.source.line().startswith('paper: "The value')


def test_the_sources_table_lists_the_files_own_items_in_file_order():
    rows = provenance.chart_rows(load(SOURCED))
    assert [(r.item, r.value, r.cls) for r in rows] == [
        ("hold", "0.5", "paper"), ("odds", "{weak: 0.5, strong: 0.5}", "literature"), ("plain", "2.0", ""),
        ("a (state)", "", "assumption"), ("a -> b", "after hold", "assumption")]
    assert rows[2].as_json()["class"] is None and rows[0].as_json()["section"] == "Robot Action Force"


@pytest.mark.parametrize("source, line, col, words", [
    ('"lit: Fitts 1954"', 5, 13, "needs {paper: <quote>, section: <section>}, {literature: <citation>} or {assumption"),
    ('{paper: "quoted", literature: "x"}', 5, 13, "exactly one of paper, literature, assumption, got paper and literature"),
    ("{section: Follower}", 5, 13, "got none of paper, literature, assumption"),
    ('{paper: "quoted"}', 5, 13, "a paper source names its section"),
    ('{literature: "Fitts 1954", section: Follower}', 5, 40, "source.section: only a paper source has a section"),
    ('{paper: "", section: Follower}', 5, 21, "hold.source.paper: an empty quote"),
    ('{paper: "...", section: Follower}', 5, 21, "an empty quote"),
    ('{assumption: "   "}', 5, 26, "hold.source.assumption: is empty"),
    ("{assumption: 3}", 5, 26, "needs text, got 3"),
    ('{asumption: "why"}', 5, 14, "unknown key 'asumption' (did you mean 'assumption'?)"),
])
def test_a_bad_parameter_source_is_one_located_error(source, line, col, words):
    text = f"statechart: c\nparameters:\n  hold:\n    value: 0.5\n    source: {source}\n"
    with pytest.raises(SpecError) as info:
        load(text)
    assert str(info.value).startswith(f"c.yaml:{line}:{col}: "), str(info.value)
    assert words in str(info.value)


def test_a_declarations_own_keys_are_closed():
    with pytest.raises(SpecError, match=r"c.yaml:3:22: unknown key 'sourc' in parameter 'hold' \(did you mean 'source'\?\)"):
        load("statechart: c\nparameters:\n  hold: {value: 0.5, sourc: {assumption: why}}\n")
    with pytest.raises(SpecError, match="c.yaml:3:9: parameter 'hold' has a `source` but no `value`"):
        load("statechart: c\nparameters:\n  hold: {source: {assumption: why}}\n")


def test_a_bad_transition_source_is_located_and_lint_lists_every_problem(tmp_path):
    chart = tmp_path / "c.yaml"
    chart.write_text("statechart: c\ninitial: a\nstates:\n  a:\n    transitions:\n"
                     "      - {to: b, when: flag, source: {paper: '', sectoin: x}}\n  b: {final: true}\n")
    lines = [str(d) for d in statecharts.lint(chart, VOCAB)]
    assert any(line.startswith(f"{chart}:6:49: source: unknown key 'sectoin'") for line in lines), lines
    assert any("source.paper: an empty quote" in line for line in lines), lines


def test_the_linter_asks_for_sources_only_when_told():
    spec = load(SOURCED)
    assert not [d for d in statecharts.lint(spec, VOCAB) if "source" in d.message]
    missing = [str(d) for d in statecharts.lint(spec, VOCAB, require_sources=True) if "source" in d.message]
    assert missing == ["c.yaml:7:3: warning: parameter plain has no `source:` (say where it comes from: "
                       "{paper: ..., section: ...}, {literature: ...} or {assumption: ...})"]


def test_a_table_with_an_entry_named_value_reads_as_a_declaration():
    """The one spelling a table gives up: an entry named `value` or `source` makes a declaration."""
    assert load("statechart: c\nparameters:\n  t: {value: 3}\n").params["t"].value == 3
    with pytest.raises(SpecError, match="unknown key 'x' in parameter 't'"):
        load("statechart: c\nparameters:\n  t: {value: 3, x: 4}\n")


def test_the_schema_takes_declarations_and_the_three_forms():
    jsonschema = pytest.importorskip("jsonschema", reason="jsonschema is not installed")
    s = schema()
    declaration = s["definitions"]["parameter"]["oneOf"][1]
    assert set(declaration["properties"]) == set(PARAMETER_KEYS)
    jsonschema.validate(yaml.safe_load(SOURCED), s)
    for bad in ({"paper": "q"}, {"literature": "x", "assumption": "y"}, {"assumption": ""}, "lit: x"):
        with pytest.raises(jsonschema.ValidationError):
            jsonschema.validate({"statechart": "c", "parameters": {"p": {"value": 1, "source": bad}}}, s)


def _without_sources(node):
    """The YAML tree with every `source:` dropped and every declaration replaced by its bare value."""
    if isinstance(node, dict):
        if "value" in node and set(node) <= set(PARAMETER_KEYS):
            return _without_sources(node["value"])
        return {k: _without_sources(v) for k, v in node.items() if k != "source"}
    if isinstance(node, list):
        return [_without_sources(v) for v in node]
    return node


@pytest.fixture(scope="module")
def unsourced(tmp_path_factory):
    folder = tmp_path_factory.mktemp("unsourced")
    for name in CHARTS:
        tree = yaml.safe_load((BEHAVIOURS / f"{name}.yaml").read_text())
        (folder / f"{name}.yaml").write_text(yaml.safe_dump(_without_sources(tree), sort_keys=False))
    return folder


@pytest.mark.parametrize("name", CHARTS[1:])
def test_a_shipped_chart_compiles_to_the_same_machine_without_its_sources(name, unsourced):
    """The sources are metadata: the parameters, the diagram (every state, guard, timer and action)
    and the compiled edges are those of the same chart with every `source:` taken out."""
    shipped = statecharts.load(BEHAVIOURS / f"{name}.yaml", require_bound=False)
    bare = statecharts.load(unsourced / f"{name}.yaml", require_bound=False)
    assert shipped.parameters == bare.parameters
    a, b = (statecharts.compile(spec, ROBOT_VOCABULARY) for spec in (shipped, bare))
    assert statecharts.dot(a) == statecharts.dot(b) and statecharts.mermaid(a) == statecharts.mermaid(b)
    assert [(e.source, e.target, e.after, e.transition.when and e.transition.when.text) for e in a.edges] == \
        [(e.source, e.target, e.after, e.transition.when and e.transition.when.text) for e in b.edges]


@pytest.mark.parametrize("text, lines", [
    ("s: {asumption: x}", ["x.yaml:1:5: s: unknown key 'asumption' (did you mean 'assumption'?)"]),
    ("s: {paper: '', section: y}", ["x.yaml:1:12: s.paper: an empty quote (quote the sentence)"]),
    ("s: {literature: Fitts 1954}", []),
])
def test_a_declared_file_kind_checks_a_source_the_same_way(text, lines):
    from proactive_hri.config import fields
    from proactive_hri.config.source import parse_yaml

    declared = fields.Map(fields={"s": fields.Provenance()})
    assert [p.line() for p in fields.check(declared, parse_yaml(text, "x.yaml"))] == lines


_SCALARS = st.one_of(st.text(max_size=8), st.sampled_from(["", "  ", "...", '""', "Fitts 1954"]), st.integers(),
                     st.none())


@settings(max_examples=300, deadline=None)
@given(st.dictionaries(st.sampled_from([*provenance.KEYS, "sorce", "note"]), _SCALARS, max_size=4))
def test_a_source_is_read_exactly_when_it_is_one_of_the_three_forms(value):
    """Over any mapping of the form keys (and stray ones) to any scalar: `read` never raises, and returns a
    Source exactly when there is one class key, `section` goes with paper and only paper, and every text
    says something; otherwise it lists the problems, each located."""
    where = Where("x.yaml", 3, 5)
    source, problems = provenance.read(value, where)
    classes = [k for k in provenance.CLASSES if k in value]
    said = all(isinstance(value[k], str) and value[k].strip(" \t\r\n\"'.…") for k in (*classes, "section")
               if k in value)
    valid = (set(value) <= set(provenance.KEYS) and len(classes) == 1 and said
             and ("section" in value) == (classes == ["paper"]))
    assert (source is not None) == valid and bool(problems) == (not valid)
    assert all(p.where == where for p in problems)  # a plain mapping: every problem at the source itself
    if source:
        assert (source.cls, source.text) == (classes[0], value[classes[0]].strip())
