"""Random `outcomes:` tables: checking one never raises, and a final state is either judged for
every partner and tray position, or named by a warning."""

from __future__ import annotations

import itertools

import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from proactive_hri import statecharts
from proactive_hri.runtime.control.vocabulary import ROBOT_VOCABULARY
from proactive_hri.runtime.outcome import ANY, judge

CHART = {
    "statechart": "random",
    "initial": "work",
    "states": {
        "work": {"transitions": [{"to": "done", "when": "stretch > 1"}, {"to": "quit", "when": "stretch > 2"},
                                 {"to": "inner", "when": "stretch > 3"}]},
        "inner": {"initial": "wait", "states": {
            "wait": {"transitions": [{"to": "ok", "when": "stretch > 4"}, {"to": "ko", "when": "stretch > 5"}]},
            "ok": {"final": True}, "ko": {"final": True}}},
        "done": {"final": True},
        "quit": {"final": True},
    },
}
FINALS = ("done", "quit", "inner.ok", "inner.ko")
PATHS = (*FINALS, *FINALS, "inner", "work", "nowhere", "inner.ok.x")
GOALS = ("robot", "human", "any", "none") * 3 + ("robots",)  # mostly valid words, now and then a typo
CLASSES = ("success", "failure", "abort", "stalemate") * 3 + ("won",)
HUMANS = ("hard", "soft", "none") * 3 + ("firm",)


def one_or_many(values):
    return st.one_of(st.sampled_from(values), st.lists(st.sampled_from(values), min_size=1, max_size=3))


rules = st.lists(st.fixed_dictionaries(
    {"class": st.sampled_from(CLASSES), "reason": st.sampled_from(("why", "a reason"))},
    optional={"final": one_or_many(PATHS), "goal": one_or_many(GOALS), "human": one_or_many(HUMANS)},
), min_size=1, max_size=6)


@settings(max_examples=150, deadline=None)
@given(rules)
def test_a_random_outcome_table_is_checked_without_a_traceback(tmp_path_factory, table):
    path = tmp_path_factory.mktemp("chart") / "random.yaml"
    path.write_text(yaml.safe_dump({**CHART, "outcomes": table}, sort_keys=False))
    diagnostics = statecharts.lint(path, ROBOT_VOCABULARY)  # never raises
    if any(d.severity == "error" for d in diagnostics):
        assert all(d.where is not None and d.where.line >= 1 for d in diagnostics)
        return
    chart = statecharts.compile(statecharts.load(path), ROBOT_VOCABULARY)
    warned = " ".join(d.message for d in diagnostics if d.severity == "warning")
    for final in FINALS:
        if f"{final!r}" in warned:
            continue
        # no warning: every human partner, wherever the tray ended, gets a class
        for commitment, tray, human in itertools.product(("hard", "soft", "none"), (None, 0, 1, 2), (0, 2, ANY)):
            cls, reason = judge(chart.outcomes, "final", final, tray, 0, human, commitment)
            assert cls in ("success", "failure", "abort", "stalemate"), (final, commitment, tray, human, reason)
