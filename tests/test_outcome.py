"""The trial outcome: the charts' declared success definitions read by a generic interpreter,
loop ends, not judged, who led, tagged dwell times, switches; every pairing config runnable; bad
human input reported as one located line with exit 2."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from proactive_hri import statecharts
from proactive_hri.runtime.cli.main import main
from proactive_hri.runtime.control.loop import BEHAVIOUR_ABORT
from proactive_hri.runtime.control.vocabulary import ROBOT_VOCABULARY
from proactive_hri.runtime.outcome import ANY, count_switches, dwell_from_states, dwell_from_trace, judge, summarise, who_led
from proactive_hri.runtime.paths import behaviours_dir, specs_dir
from proactive_hri.runtime.trial import run_trial

TRIALS = specs_dir() / "trials"
PAIRINGS = sorted(p for p in TRIALS.glob("*.yaml") if p.stem.split("_vs_")[0] in ("follower", "hard", "soft"))
G1, G2, G3 = 0, 1, 2


def chart(name: str):
    return statecharts.compile(statecharts.load(behaviours_dir() / f"{name}.yaml", require_bound=False),
                               ROBOT_VOCABULARY)


CHARTS = {name: chart(name) for name in ("kcg", "follower", "hard", "soft")}


# ---- the paper's success definitions, as the shipped charts declare them ----
@pytest.mark.parametrize(
    "role, final, commitment, robot, human, reached, expected",
    [
        ("hard", "commit.nominal", "soft", G1, G3, G1, "success"),
        ("hard", "on_goal_site", "hard", G1, G3, G3, "failure"),
        ("hard", "abort", "hard", G1, G3, None, "abort"),
        ("hard", "stalemate", "hard", G1, G3, None, "stalemate"),
        ("hard", "commit.stalemate", "none", G1, ANY, G1, "stalemate"),  # stopped, even if it drifted onto a goal
        ("soft", "commit_human.nominal", "soft", G1, G3, G3, "success"),
        ("soft", "commit.nominal", "soft", G1, G3, G1, "success"),
        ("soft", "commit.forced", "soft", G1, G3, G2, "failure"),  # a misunderstanding: the third goal
        ("soft", "on_goal_site", "none", G1, ANY, G1, "success"),
        ("soft", "commit_human.nominal", "none", G1, G3, G3, "failure"),  # deferred to a human with no goal
        ("soft", "commit.forced", "hard", G1, G3, G1, "failure"),
        ("soft", "follow.commit.nominal", "hard", G1, G3, G3, "success"),
        ("soft", "follow.stalemate", "hard", G1, G3, None, "stalemate"),
        ("soft", "abort", "soft", G1, G3, None, "abort"),
        ("follower", "commit.nominal", "hard", None, G2, G2, "success"),
        ("follower", "commit.nominal", "soft", None, G2, G1, "failure"),  # a swapped goal fails, as in the paper
        ("follower", "commit.nominal", "none", None, G3, G3, "success"),  # the goal a goal-less human chose
        ("follower", "commit.forced", "none", None, G3, G1, "failure"),
        ("follower", "on_goal_site", "none", None, ANY, G1, "success"),  # it never chose: any goal
        ("follower", "stalemate", "hard", None, G2, None, "stalemate"),
        ("kcg", "nominal", "hard", G2, G2, G2, "success"),
        ("kcg", "forced", "hard", G2, G2, G1, "failure"),
        ("kcg", "stalemate", "hard", G2, G2, None, "stalemate"),
    ],
)
def test_the_shipped_charts_declare_the_papers_definitions(role, final, commitment, robot, human, reached, expected):
    cls, reason = judge(CHARTS[role].outcomes, "final", final, reached, robot, human, commitment)
    assert cls == expected, reason
    assert reason and "\n" not in reason


def test_soft_with_no_human_partner_is_not_judged_and_says_why():
    cls, reason = judge(CHARTS["soft"].outcomes, "final", "commit.nominal", G1, G1, None, None, chart="'soft'")
    assert cls is None
    assert reason == "not judged: no outcome rule of 'soft' holds for a trial ending in 'commit.nominal', tray on g1, no human"


# ---- the loop's own ends, and charts that judge nothing ----
def test_the_loops_own_ends_have_classes_whatever_the_chart():
    rules = CHARTS["hard"].outcomes
    assert judge(rules, "abort", None, None, G1, G3, "soft", safety="stale force data (0.060 s old)") == \
        ("abort", "the safety supervisor stopped the robot (stale force data (0.060 s old))")
    assert judge(rules, "final", "commit.nominal", G1, G1, G3, "soft", safety="non-finite sensor data")[0] == "abort"
    assert judge(rules, "timeout", None, None, G1, G3, "soft")[0] == "stalemate"
    assert judge(rules, "no-grasp", None, None, G1, G3, "soft")[0] is None
    # the chart's own abort ramp trips the supervisor too: then the chart's final decides
    assert judge(rules, "abort", "stalemate", None, G1, G3, "soft", safety=BEHAVIOUR_ABORT)[0] == "stalemate"
    assert judge(rules, "abort", "abort", None, G1, G3, "soft", safety=BEHAVIOUR_ABORT)[0] == "abort"


def test_a_goal_site_before_any_final_is_judged_by_the_rules_without_final():
    assert judge(CHARTS["hard"].outcomes, "goal site", None, G1, G1, G3, "soft")[0] == "success"
    assert judge(CHARTS["hard"].outcomes, "goal site", None, G3, G1, G3, "soft")[0] == "failure"


def test_a_chart_without_outcomes_is_not_judged():
    assert judge(None, "final", "done", G1, G1, G1, "soft", chart="'mine'") == \
        (None, "not judged: 'mine' declares no outcomes")


LOCAL = statecharts.loads("""
statechart: local
outcomes:
  - {final: a, goal: none, class: stalemate, reason: on no goal}
  - {final: a, goal: any, human: [hard, soft], class: failure, reason: "any goal, a committed human"}
  - {final: b, goal: human, class: success, reason: the human's goal}
  - {final: b, goal: [robot, none], class: abort, reason: robot or none}
initial: s
states:
  s:
    transitions: [{to: a, when: stretch > 1}, {to: b, when: stretch > 2}]
  a: {final: true}
  b: {final: true}
""", "local.yaml")


@pytest.mark.parametrize("final, reached, robot, human, commitment, expected", [
    ("a", None, G1, G2, "soft", "stalemate"),
    ("a", G3, G1, G2, "soft", "failure"),
    ("a", G3, G1, G2, "none", None),  # `human:` not met, and no later rule
    ("b", G2, G1, G2, "none", "success"),
    ("b", G3, G1, ANY, "none", "success"),  # a human with no goal that never chose: any goal
    ("b", G1, G1, G2, "hard", "abort"),
    ("b", None, G1, G2, "hard", "abort"),
    ("b", G3, G1, G2, "hard", None),
    ("b", G3, G1, None, None, None),  # nobody at the handle: `human` is no goal
])
def test_each_goal_condition_and_class(final, reached, robot, human, commitment, expected):
    rules = statecharts.compile(LOCAL, ROBOT_VOCABULARY).outcomes
    cls, reason = judge(rules, "final", final, reached, robot, human, commitment)
    assert cls == expected, reason
    if expected is None:
        assert reason.startswith("not judged: no outcome rule")


def test_who_led():
    assert who_led(G1, G3, G3, G1, False, False) == "robot"
    assert who_led(G1, G3, G3, G3, False, False) == "human"
    assert who_led(G2, G2, G2, G2, False, False) == "both"
    assert who_led(G1, G3, G2, G2, False, False) == "neither"
    assert who_led(G1, G3, G3, G3, True, False) == "none"
    assert who_led(None, None, G3, G3, False, True) == "human"  # a goal-less human took the initiative


# ---- tagged dwell and switches ----
TAGS = {"negotiate": frozenset(), "negotiate.agreement": frozenset({"agreement"}),
        "negotiate.disagreement": frozenset({"disagreement"}), "ahg": frozenset({"attempt"}),
        "ahg.agreement": frozenset({"agreement", "attempt"}), "ahg.disagreement": frozenset({"disagreement", "attempt"}),
        "commit_human": frozenset(), "commit_human.carry": frozenset()}
LANDING = {"negotiate.disagreement": "negotiate.disagreement", "ahg": "ahg.agreement",
           "ahg.disagreement": "ahg.disagreement", "ahg.agreement": "ahg.agreement", "commit_human": "commit_human.carry"}
TRACE = [
    (1.0, "negotiate.agreement", "negotiate.disagreement"),
    (2.5, "negotiate", "ahg"),  # declared on the compound: not a switch, whatever leaf it left
    (3.0, "ahg.agreement", "ahg.disagreement"),
    (3.4, "ahg.disagreement", "ahg.agreement"),
    (4.0, "ahg.agreement", "commit_human"),
]


def test_switches_count_transitions_between_agreement_and_disagreement_tags_only():
    assert count_switches(TRACE, TAGS) == 3
    assert count_switches(TRACE, {}) == 0  # a chart without tags has no switches


def test_dwell_from_the_trace_matches_the_recorded_states():
    t = np.arange(0.5, 5.0, 0.002)
    states = []
    for time in t:
        if time < 1.0:
            states.append("negotiate.agreement")
        elif time < 2.5:
            states.append("negotiate.disagreement")
        elif time < 3.0:
            states.append("ahg.agreement")
        elif time < 3.4:
            states.append("ahg.disagreement")
        elif time < 4.0:
            states.append("ahg.agreement")
        else:
            states.append("commit_human.carry")
    dwell = dwell_from_trace(TRACE, 0.5, 5.0, "negotiate.agreement", LANDING.__getitem__, TAGS)
    assert dwell == pytest.approx({"agreement": 0.5 + 0.5 + 0.6, "disagreement": 1.5 + 0.4, "attempt": 1.5})
    assert dwell_from_states(t, states, 0.5, TAGS) == pytest.approx(dwell, abs=0.005)
    assert dwell_from_states(t, states, 0.5, {}) == {}


# ---- every pairing runs and states its outcome ----
def test_there_is_a_config_for_every_pairing():
    names = {p.stem for p in PAIRINGS}
    for robot in ("hard", "soft"):
        for human in ("hard", "soft"):
            assert {f"{robot}_vs_{human}_same", f"{robot}_vs_{human}_diff"} <= names
        assert f"{robot}_vs_none" in names
    assert {"follower_vs_hard", "follower_vs_soft", "follower_vs_none"} <= names


@pytest.mark.slow
@pytest.mark.parametrize("path", PAIRINGS, ids=lambda p: p.stem)
def test_every_pairing_runs_to_a_stated_outcome(path):
    result = run_trial(path)
    outcome = summarise(result)
    assert outcome.behaviour == path.stem.split("_vs_")[0]
    assert outcome.human_commitment == path.stem.split("_vs_")[1].split("_")[0]
    assert outcome.led_by in ("robot", "human", "both", "neither", "none")
    assert outcome.class_ in ("success", "failure", "abort", "stalemate") and outcome.success in (True, False)
    assert outcome.duration_s > 0 and outcome.peak_stretch_N is not None
    assert set(outcome.dwell_s) == set(result.chart.tag_names) and outcome.switches >= 0
    if path.stem.endswith("_same"):
        assert outcome.tray_goal == outcome.robot_goal == outcome.human_goal
    json.dumps(outcome.to_dict())


def test_json_output_carries_the_outcome(capsys):
    assert main(["run", str(TRIALS / "hard_vs_soft_diff.yaml"), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    for key in ("led_by", "tray_goal", "class", "reason", "success", "abort", "dwell_s", "switches",
                "peak_stretch_N", "duration_s", "human_commitment", "human_goal", "human_events"):
        assert key in data
    assert set(data["dwell_s"]) == {"perception", "agreement", "disagreement"}


# ---- bad input: one line, file:line, the key, exit 2 ----
def _trial(tmp_path: Path, partner_lines: str) -> Path:
    path = tmp_path / "trial.yaml"
    path.write_text(
        "behaviour: soft\nrobot_goal: g1\nseed: 1\npartner:\n  kind: human\n" + partner_lines + "limits: {duration: 5}\n"
    )
    return path


@pytest.mark.parametrize(
    "lines, line_no, words",
    [
        ("  commitment: firm\n  goal: g2\n  population: population\n", 6, "partner.commitment: needs one of hard, soft, none, got 'firm'"),
        ("  commitment: soft\n  goal: g9\n  population: population\n", 7, "partner.goal: g9 is not a goal of this layout"),
        ("  commitment: soft\n  goal: g2\n  population: population\n  parameters: {swap_prob: 2.0}\n", 9,
         "swap_prob: needs a finite number >= 0 and <= 1, got 2.0"),
        ("  commitment: soft\n  goal: g2\n  population: population\n  parameters: {reaction_time: -0.2}\n", 9,
         "reaction_time: needs a finite number >= 0 and <= 2 s, got -0.2"),
        ("  commitment: soft\n  goal: g2\n  population: nobody\n", 8, "no population file"),
    ],
)
def test_bad_human_input_is_one_located_line_and_exit_2(tmp_path, capsys, lines, line_no, words):
    path = _trial(tmp_path, lines)
    assert main(["run", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err
    assert f"{path}:{line_no}:" in err
    assert words in err


def test_a_bad_population_file_is_reported_at_its_own_line(tmp_path, capsys):
    text = (specs_dir() / "humans" / "population.yaml").read_text()
    bad = text.replace("indecision_prob:\n    {dist: uniform, low: 0.0, high: 0.06,",
                       "indecision_prob:\n    {dist: uniform, low: 0.0, high: 1.5,")
    assert bad != text
    (tmp_path / "pop.yaml").write_text(bad)
    path = _trial(tmp_path, "  commitment: soft\n  goal: g2\n  population: pop.yaml\n")
    assert main(["run", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    line = next(i for i, l in enumerate(bad.splitlines(), 1) if l.startswith("  indecision_prob:"))
    assert f"pop.yaml:{line}:" in err and "indecision_prob" in err and "probability" in err
