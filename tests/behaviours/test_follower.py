"""Follower: passive while the perception block accumulates intent; then KCG to the most likely goal."""

import pytest


def test_starts_passive_and_perceiving(run):
    r = run("follower")
    assert r.machine.configuration == ("perceive",)
    assert r.robot.names()[:2] == ["release", "reset_intent"]
    assert r.robot.f_ref == 0.0 and r.robot.goal is None


def test_idle_human_keeps_the_robot_perceiving(run):
    r = run("follower")
    r.step(200)
    assert r.leaf == "perceive" and r.robot.inputs["evidence_time"] == 0.0


def test_timer_threshold_on_evidence_then_kcg_to_most_likely_goal(run):
    r = run("follower")
    r.step(10, intent=0)
    r.step(20)  # idle: no evidence accrues
    r.step(30, intent=2)
    assert r.leaf == "perceive"  # 0.8 s of evidence
    r.step(12, intent=2)
    assert r.machine.configuration == ("commit", "commit.carry")
    assert r.robot.last("aim") == ("aim", 2)
    assert r.robot.inputs["evidence_time"] == pytest.approx(1.0, abs=0.03)


def test_goal_is_fixed_when_the_threshold_is_met(run):
    r = run("follower")
    r.step(60, intent=1)
    assert r.leaf == "commit.carry"
    r.robot.inputs["likely_goal"] = 0  # later evidence does not move the chosen goal
    r.robot.on_goal = 1
    r.step(intent=0)
    assert r.machine.final == "commit.nominal"


def test_misread_intent_ends_in_forced_termination(run):
    r = run("follower")
    r.step(60, intent=1)
    r.robot.on_goal = 2
    r.step(intent=2)
    assert r.machine.final == "commit.forced"


def test_readings_an_idle_spell_separates_from_the_action_are_dropped(run):
    # A holding hand's load read as g2, the slow start of the move idle, then the move toward g1:
    # the block perceives the action, not the hold, however long the hold was read.
    r = run("follower")
    gap = r.chart.spec.parameters["action_gap"]
    r.step(45, intent=1)  # 0.9 s of the hold, short of the timer threshold
    r.step(round(gap / r.robot.period) + 5)  # idle longer than action_gap
    assert r.robot.inputs["evidence_time"] == 0.0
    r.step(60, intent=0)
    assert r.robot.last("aim") == ("aim", 0)


def test_a_dip_shorter_than_the_gap_keeps_the_evidence(run):
    r = run("follower")
    gap = r.chart.spec.parameters["action_gap"]
    r.step(30, intent=2)
    r.step(max(1, round(gap / r.robot.period) - 5))  # a dip below the idle threshold inside the action
    assert r.robot.inputs["evidence_time"] == pytest.approx(0.6, abs=0.03)
    r.step(25, intent=1)  # the dip did not cost the 0.6 s of g3: g3 still leads the vote
    assert r.leaf == "commit.carry" and r.robot.last("aim") == ("aim", 2)


def test_the_gap_is_longer_than_a_reaction_time(run):
    # The chart's stated reason for its value: a moving hand's brief dips do not end the action.
    r = run("follower")
    assert 0.3 <= r.chart.spec.parameters["action_gap"] < r.chart.spec.parameters["perceive_time"]


@pytest.mark.parametrize("gap", [0.0, -1.0])
def test_a_gap_that_is_no_idle_spell_is_refused(gap):
    # With action_gap <= 0 every reading would be dropped as it comes: no perception step could decide.
    from proactive_hri import statecharts
    from proactive_hri.runtime.control.vocabulary import ROBOT_VOCABULARY
    from proactive_hri.runtime.paths import behaviours_dir

    spec = statecharts.load(behaviours_dir() / "follower.yaml", overrides={"action_gap": gap})
    with pytest.raises(statecharts.SpecError, match=r"common.yaml:\d+:\d+: constraint `action_gap > 0` does not hold"):
        statecharts.compile(spec, ROBOT_VOCABULARY)
