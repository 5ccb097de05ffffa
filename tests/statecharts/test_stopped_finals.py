"""A final state entered with a stopping action (the robot's `abort_ramp`) is never classed success
or failure: the check finds exactly the rules that would, judged as the runtime judges a trial."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from proactive_hri import statecharts
from proactive_hri.runtime.charts import search_path
from proactive_hri.runtime.control.vocabulary import ROBOT_VOCABULARY
from proactive_hri.runtime.outcome import ANY, rule_holds
from proactive_hri.runtime.paths import behaviours_dir
from proactive_hri.statecharts import ActionDecl, InputDecl, Vocabulary
from proactive_hri.statecharts.language import COMMITMENTS, OUTCOME_CLASSES, OUTCOME_GOALS
from proactive_hri.statecharts.meaning import classes_of
from proactive_hri.statecharts.model import SpecError

CHART = """\
statechart: t
parameters: {limit: 1.0}
initial: a
states:
  a:
    transitions:
      - {to: halted, when: x > limit}
      - {to: done, when: x < 0}
      - {to: idle, after: 5}
  halted: {enter: [halt], final: true}
  done: {enter: [go], final: true}
  idle: {final: true}
outcomes:
"""
FINALS = ("halted", "done", "idle")


def vocabulary(stops: bool) -> Vocabulary:
    return Vocabulary.of(InputDecl("x"), ActionDecl("halt", stops=stops), ActionDecl("go"))


def flow(values) -> str:
    return "[" + ", ".join(values) + "]"


rules = st.lists(st.fixed_dictionaries({
    "final": st.none() | st.lists(st.sampled_from(FINALS), min_size=1, max_size=3, unique=True),
    "goal": st.none() | st.lists(st.sampled_from(OUTCOME_GOALS), min_size=1, max_size=4, unique=True),
    "human": st.none() | st.lists(st.sampled_from(COMMITMENTS), min_size=1, max_size=3, unique=True),
    "class": st.sampled_from(OUTCOME_CLASSES)}), min_size=1, max_size=6)


def write(tmp_path, rules) -> tuple:
    lines = []
    for rule in rules:
        keys = [f"{k}: {flow(v)}" for k, v in rule.items() if k != "class" and v is not None]
        lines.append("  - {" + ", ".join([*keys, f"class: {rule['class']}", "reason: r"]) + "}")
    path = tmp_path / "t.yaml"
    path.write_text(CHART + "\n".join(lines) + "\n")
    first = CHART.count("\n") + 1  # the line of the first rule
    return path, first


def classed_as_carried(judgements) -> set[int]:
    """Rules (by index) that the runtime's judge would give a trial ending in `halted`, when their class
    is success or failure: every robot goal, human goal (incl. none assigned, any), tray site, partner."""
    found = set()
    for robot in (0, 1, None):
        for human in (0, 1, 2, ANY, None):
            for tray in (0, 1, 2, None):
                for commitment in COMMITMENTS:
                    first = next((i for i, j in enumerate(judgements)
                                  if rule_holds(j, "halted", tray, robot, human, commitment)), None)
                    if first is not None and judgements[first].rule.cls in ("success", "failure"):
                        found.add(first)
    return found


@settings(max_examples=150, deadline=None)
@given(rules=rules)
def test_the_rules_flagged_are_those_that_class_a_stopped_trial_success_or_failure(tmp_path_factory, rules):
    path, first = write(tmp_path_factory.mktemp("c"), rules)
    judgements = statecharts.compile(statecharts.load(path), vocabulary(stops=False)).outcomes
    expected = classed_as_carried(judgements)
    try:
        statecharts.compile(statecharts.load(path), vocabulary(stops=True))
        errors = []
    except SpecError as exc:
        errors = [exc, *exc.others]
    assert all("'halted'" in e.message and "stops the robot" in e.message for e in errors)
    assert {e.where.line - first for e in errors} == expected


def test_a_stopped_final_with_its_own_rule_passes_and_without_it_names_the_fix(tmp_path):
    path = tmp_path / "t.yaml"
    path.write_text(CHART + "  - {goal: any, class: success, reason: on a site}\n  - {class: failure, reason: r}\n")
    with pytest.raises(SpecError) as info:
        statecharts.compile(statecharts.load(path), vocabulary(stops=True))
    assert info.value.where.line == CHART.count("\n") + 1 and info.value.where.col == 5
    assert "put a rule `{final: [halted], class: abort, reason: ...}` before this one" in info.value.hint
    path.write_text(CHART + "  - {final: halted, class: abort, reason: stopped}\n  - {class: success, reason: r}\n")
    statecharts.compile(statecharts.load(path), vocabulary(stops=True))


def test_the_shipped_behaviours_and_the_readme_chart_class_their_stops_as_stops(tmp_path):
    assert ROBOT_VOCABULARY.actions["abort_ramp"].stops
    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text()
    mine = re.search(r"```yaml\n# cautious.yaml\n(.*?)```", readme, flags=re.S).group(1)
    (tmp_path / "cautious.yaml").write_text(mine)
    paths = [tmp_path / "cautious.yaml", *(behaviours_dir() / f"{n}.yaml" for n in ("kcg", "follower", "hard", "soft"))]
    for path in paths:
        chart = statecharts.compile(statecharts.load(path, require_bound=False, search=search_path()), ROBOT_VOCABULARY)
        stopped = [n.path for n in chart.nodes if n.final and any(c.name == "abort_ramp" for c in n.state.enter)]
        assert stopped
        for final in stopped:
            assert set(classes_of(chart.outcomes, final)) <= {"abort", "stalemate"}, (path, final)
