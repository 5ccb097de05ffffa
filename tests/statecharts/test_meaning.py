"""`outcomes:`, `tags:` and `constraints:`: loaded, resolved through includes, every mistake one
located error, constraints checked after overrides, the schema and diagrams carry them."""

import pytest

from proactive_hri import statecharts
from proactive_hri.statecharts.meaning import classes_of
from proactive_hri.statecharts.schema import schema

INNER = """
statechart: inner
parameters:
  goal: null
  hold: 1.0
constraints:
  - hold > 0.5
tags:
  busy: [work]
initial: work
states:
  work:
    enter: point(goal)
    transitions:
      - {to: done, after: hold}
  done: {final: true}
"""

OUTER = """
statechart: outer
parameters:
  switch: 0.3
  settle: 1.0
constraints:
  - {check: switch < settle, doc: switching must be possible before settling}
tags:
  agreement: [talk.agree]
  disagreement: [talk.disagree]
  talking: [talk]
outcomes:
  - {final: quit, class: abort, reason: the robot gave up}
  - {final: [carry.done], human: soft, goal: [robot, human], class: success, reason: either goal}
  - {final: carry, class: failure, reason: another goal}
initial: talk
states:
  talk:
    initial: agree
    states:
      agree:
        transitions:
          - {to: disagree, when: flag, after: switch}
          - {to: carry, after: settle}
      disagree:
        transitions:
          - {to: agree, when: not flag}
    transitions:
      - {to: quit, when: x > 5}
  carry:
    include: inner
    with: {goal: seen}
  quit: {final: true}
"""


@pytest.fixture
def outer(write, vocab):
    write("inner", INNER)
    return statecharts.compile(statecharts.load(write("outer", OUTER)), vocab)


def test_tags_hold_in_every_state_inside_and_come_with_an_include(outer):
    assert outer.tags["talk.agree"] == {"agreement", "talking"}
    assert outer.tags["talk.disagree"] == {"disagreement", "talking"}
    assert outer.tags["carry.work"] == {"busy"}
    assert outer.tags["quit"] == frozenset()
    assert outer.tag_names == ("agreement", "busy", "disagreement", "talking")


def test_outcome_rules_resolve_compounds_to_their_finals(outer):
    finals = [j.finals for j in outer.outcomes]
    assert finals == [{"quit"}, {"carry.done"}, {"carry.done"}]
    assert classes_of(outer.outcomes, "carry.done") == ["success", "failure"]
    assert classes_of(outer.outcomes, "quit") == ["abort"]


def test_a_chart_without_outcomes_has_none(write, vocab):
    chart = statecharts.compile(statecharts.load(write("inner", INNER), {"goal": 0}), vocab)
    assert chart.outcomes is None and chart.spec.outcomes is None


def test_the_landing_leaf_of_a_compound(outer):
    assert outer.initial_leaf == "talk.agree"
    assert outer.landing("carry") == "carry.work"
    assert outer.landing("quit") == "quit"


@pytest.mark.parametrize("old, new, line, message", [
    ("final: quit,", "final: quitt,", 12, "outcome rule: no state 'quitt' (did you mean 'quit'?)"),
    ("final: carry,", "final: talk,", 14, "outcome rule: 'talk' is not a final state and holds none"),
    ("class: abort", "class: aborted", 12, "`class: aborted` is not one of success, failure, abort, stalemate "
                                           "(did you mean 'abort'?)"),
    ("goal: [robot, human]", "goal: [robot, partner]", 13, "`goal: partner` is not one of robot, human, any, none"),
    ("human: soft", "human: firm", 13, "`human: firm` is not one of hard, soft, none"),
    ("reason: the robot gave up}", "why: x}", 12, "unknown key 'why' in an outcome rule"),
    ("class: abort, reason: the robot gave up", "class: abort", 12, "outcome rule without `reason`"),
    ("talking: [talk]", "talking: [tallk]", 10, "tag 'talking': 'outer' has no state 'tallk' (did you mean 'talk'?)"),
    ("talking: [talk]", "talking: [talk.agree.x]", 10, "tag 'talking': 'outer' has no state 'talk.agree.x'"),
    ("talking: [talk]", "talking: [3]", 10, "`talking: 3` is not a state path"),
    ("switch < settle", "switch + settle", 6, "constraint `switch + settle` must be bool, got number"),
    ("switch < settle", "switch <", 6, "expression `switch <` does not parse"),
    ("switch < settle", "x < settle", 6, "constraint `x < settle`: 'x' is an input; constraints are over parameters"),
    ("switch < settle", "swich < settle", 6, "unknown name 'swich'"),
])
def test_every_mistake_is_one_located_error(write, vocab, old, new, line, message):
    write("inner", INNER)
    assert old in OUTER
    diagnostics = statecharts.lint(write("outer", OUTER.replace(old, new)), vocab)
    errors = [d for d in diagnostics if d.severity == "error"]
    assert len(errors) == 1, errors
    assert errors[0].where.line == line and message in str(errors[0]), str(errors[0])


def test_a_constraint_is_checked_after_overrides_with_the_values(write, vocab):
    write("inner", INNER)
    path = write("outer", OUTER)
    with pytest.raises(statecharts.SpecError) as caught:
        statecharts.compile(statecharts.load(path, {"switch": 1.5}), vocab)
    assert str(caught.value) == (f"{path}:6:13: constraint `switch < settle` does not hold: switch = 1.5 (overridden), "
                                 "settle = 1 (switching must be possible before settling)")


def test_an_included_charts_constraint_is_checked_with_its_bound_values(write, vocab):
    write("inner", INNER)
    path = write("outer", OUTER)
    with pytest.raises(statecharts.SpecError, match=r"inner.yaml:6:5: constraint `hold > 0.5` does not hold: hold = 0.2"):
        statecharts.compile(statecharts.load(path, {"inner.hold": 0.2}), vocab)


def test_a_library_constraint_reaches_the_charts_that_use_it_once(write, vocab):
    write("lib", "statechart: lib\nparameters: {low: 1.0, high: 2.0}\nconstraints: [low < high]\n")
    path = write("top", "statechart: top\nuses: lib\ninitial: a\nstates:\n  a:\n    transitions: [{to: b, after: high}]\n"
                        "  b: {final: true}\n")
    assert statecharts.lint(path, vocab) == []
    diagnostics = statecharts.lint(path, vocab, overrides={"low": 3.0})
    assert [d.message for d in diagnostics] == ["constraint `low < high` does not hold: low = 3 (overridden), high = 2"]


def test_outcomes_and_tags_need_states(write, vocab):
    path = write("lib", "statechart: lib\nparameters: {a: 1.0}\ntags: {x: [a]}\n")
    with pytest.raises(statecharts.SpecError, match="`tags` without `states`"):
        statecharts.load(path)


def test_a_final_some_partner_cannot_reach_a_rule_for_is_a_warning(write, vocab):
    write("inner", INNER)
    text = OUTER.replace("  - {final: carry, class: failure, reason: another goal}\n", "")
    warnings = [d for d in statecharts.lint(write("outer", text), vocab) if d.severity == "warning"]
    assert [d.message for d in warnings] == [
        "outcomes: a trial ending in 'carry.done' with a hard or soft or none human may match no rule"]
    assert statecharts.lint(write("outer", OUTER), vocab) == []


def test_the_schema_declares_the_new_keys():
    s = schema()
    assert {"outcomes", "tags", "constraints"} <= set(s["properties"])
    assert s["definitions"]["outcome"]["properties"]["class"]["enum"] == ["success", "failure", "abort", "stalemate"]


def test_the_schema_accepts_the_example_and_refuses_a_bad_class():
    jsonschema = pytest.importorskip("jsonschema")
    import yaml

    jsonschema.validate(yaml.safe_load(OUTER), schema())
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(yaml.safe_load(OUTER.replace("class: abort", "class: won")), schema())


def test_diagrams_show_tags_classes_and_constraints(outer):
    text = statecharts.mermaid(outer)
    assert 'state "agree «agreement»"' in text and 'state "talk «talking»"' in text
    assert 'state "quit => abort"' in text and 'state "done => success / failure"' in text
    assert "%% constraint: switch < settle" in text
    assert "constraints: switch < settle" in statecharts.dot(outer)


def test_the_languages_commitments_are_the_simulated_humans():
    from proactive_hri.plant.humans.params import COMMITMENTS

    assert statecharts.language.COMMITMENTS == COMMITMENTS
