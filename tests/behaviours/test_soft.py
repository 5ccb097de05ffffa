"""Soft goal: the hard cycle, plus Attempt Human Goal above F_C, Follower after too long in AHG disagreement."""

import pytest

from proactive_hri import statecharts
from proactive_hri.runtime.paths import behaviours_dir

_COMMON = statecharts.load(behaviours_dir() / "common.yaml").parameters  # the tests follow a retuning
F_C, F_ABORT = float(_COMMON["F_C"]), float(_COMMON["F_abort"])
MID = (F_C + F_ABORT) / 2  # above F_C, below F_abort: AHG, no abort

G_R, G_H = 0, 1


def test_same_cycle_as_hard_with_softer_odds(run):
    r = run("soft", robot_goal=G_R, switch_hold=0.0)
    assert r.machine.configuration == ("negotiate", "negotiate.perceive")
    name, odds = r.robot.calls[1]
    assert name == "sample_force" and max(odds, key=odds.get) == "medium"
    r.step(2, intent=G_H)
    assert r.leaf == "negotiate.disagreement" and r.robot.last("ramp_force")[1] > 0
    r.step(intent=G_R)
    assert r.leaf == "negotiate.agreement" and r.robot.last("ramp_force")[1] < 0


def test_robot_goal_prevails_after_sustained_agreement(run):
    r = run("soft", robot_goal=G_R, switch_hold=0.0)
    r.step(52, intent=G_R)
    assert r.leaf == "commit.carry"
    r.robot.on_goal = G_R
    r.step()
    assert r.machine.final == "commit.nominal"


@pytest.mark.parametrize("stretch, leaf", [(F_C, "negotiate.disagreement"), (F_C + 0.5, "ahg.perceive"),
                                           (F_ABORT, "ahg.perceive"), (F_ABORT + 0.5, "abort")])
def test_stretch_thresholds(run, stretch, leaf):
    r = run("soft", robot_goal=G_R, switch_hold=0.0)
    r.step(3, intent=G_H)
    r.step(intent=G_H, stretch=stretch)
    assert r.leaf == leaf


def test_ahg_adopts_the_perceived_human_goal(run):
    r = run("soft", robot_goal=G_R, switch_hold=0.0)
    r.step(3, intent=G_H)
    r.step(intent=G_H, stretch=MID)
    assert r.leaf == "ahg.perceive"  # the familiar cycle, entered as negotiate's
    assert r.robot.last("adopt_perceived_goal") and r.robot.goal == G_H
    r.step(2, intent=G_H)  # the human agrees with the adopted goal
    assert r.leaf == "ahg.agreement" and r.robot.last("ramp_force")[1] < 0


def test_ahg_adopts_the_goal_the_disagreement_voted_for_not_the_last_sample(run):
    r = run("soft", robot_goal=G_R)
    r.step(40, intent=G_H)  # perceived, then 0.5 s of disagreement reading g2
    assert r.leaf == "negotiate.disagreement"
    r.step(5, intent=2)  # a misread g3 ...
    r.step(intent=2, stretch=MID)  # ... as the stretch force crosses F_C
    assert r.leaf == "ahg.perceive" and r.robot.last_human_goal == 2
    assert r.robot.goal == G_H


def test_ahg_correct_interpretation_ends_in_kcg_toward_the_human_goal(run):
    r = run("soft", robot_goal=G_R, switch_hold=0.0)
    r.step(2, intent=G_H)
    r.step(intent=G_H, stretch=MID)
    r.step(50, intent=G_H)  # one tick of perception, then agreement: 0.98 s of it
    assert r.leaf == "ahg.agreement"
    r.step(intent=G_H)
    assert r.machine.configuration == ("commit_human", "commit_human.carry")
    assert r.robot.last("aim") == ("aim", G_H)
    r.robot.on_goal = G_H
    r.step()
    assert r.machine.final == "commit_human.nominal"


def test_too_long_in_ahg_disagreement_switches_to_follower(run):
    r = run("soft", robot_goal=G_R, switch_hold=0.0)
    r.step(2, intent=G_H)
    r.step(intent=G_H, stretch=MID)  # AHG toward g_H ...
    r.step(intent=2)  # ... but the human wants g3: misread (perceive, agreement, disagreement in one tick)
    assert r.leaf == "ahg.disagreement" and r.robot.last("ramp_force")[1] > 0
    entered = r.robot.t
    r.step(99, intent=2)
    assert r.leaf == "ahg.disagreement"
    r.step(intent=2)
    assert r.robot.t - entered == pytest.approx(2.0)
    assert r.machine.configuration == ("follow", "follow.perceive")
    assert r.robot.goal is None and r.robot.f_ref == 0.0  # the Follower releases F_ref
    r.step(60, intent=2)
    assert r.leaf == "follow.commit.carry" and r.robot.goal == 2
    r.robot.on_goal = 2
    r.step(intent=2)
    assert r.machine.final == "follow.commit.nominal"


def test_ahg_abort(run):
    r = run("soft", robot_goal=G_R, switch_hold=0.0)
    r.step(intent=G_H, stretch=MID)
    r.step(intent=G_H, stretch=F_ABORT + 1.0)
    assert r.machine.final == "abort"
