"""The AHG vote on the real `RobotInterface` (no plant)."""

import numpy as np

from proactive_hri.plant.goals import GoalLayout
from proactive_hri.runtime.control.action_force import ActionForce
from proactive_hri.runtime.control.force_levels import ForceLevels
from proactive_hri.runtime.control.interface import RobotInterface, perceived_goal
from proactive_hri.runtime.control.vocabulary import ROBOT_VOCABULARY

PERIOD = 0.02  # s, the HLC period at 50 Hz


def robot() -> RobotInterface:
    force = ActionForce(0.2, 2.0, 12.0, 1 / 500)
    return RobotInterface(force, ForceLevels(["weak"], 2.0, 12.0, 0.6), GoalLayout(), PERIOD,
                          np.random.default_rng(0), lambda: 0.0)


def tick(r: RobotInterface, intent, active: bool = True, n: int = 1):
    for _ in range(n):
        r.refresh(0.0, 0.0, intent, active, 0.0)


def test_the_vote_is_declared_and_bound():
    assert "adopt_perceived_goal" in ROBOT_VOCABULARY.actions
    b = robot().bindings()
    assert set(ROBOT_VOCABULARY.actions) <= set(b.actions) and set(ROBOT_VOCABULARY.inputs) <= set(b.inputs)


def test_perceived_goal_is_the_vote_of_the_readings_not_the_last_one():
    r = robot()
    r.aim(0)
    for intent, n in ((1, 30), (2, 5)):  # mostly g2, a misread g3 last
        for _ in range(n):
            tick(r, intent)
            r.accumulate_intent()
    assert r.last_human_goal == 2
    r.adopt_perceived_goal()
    assert r.inputs["aimed_goal"] == 1


def test_perceived_goal_leaves_out_the_aimed_goal_and_falls_back_to_the_last_reading():
    assert perceived_goal([3.0, 1.0, 0.5], aimed=0, last_reading=2) == 1  # the aimed goal has no vote
    assert perceived_goal([3.0, 0.0, 0.0], aimed=0, last_reading=2) == 2  # no other goal read: the last reading
    assert perceived_goal([0.0, 0.0, 0.0], aimed=None, last_reading=None) is None
    assert perceived_goal([0.0, 1.0, 1.0], aimed=0, last_reading=None) == 1  # a tie: the lower goal


def test_idle_for_counts_unbroken_idle_ticks():
    r = robot()
    tick(r, None, active=False, n=10)
    assert abs(r.inputs["idle_for"] - 10 * PERIOD) < 1e-9
    tick(r, 1)
    assert r.inputs["idle_for"] == 0.0


def test_drop_intent_after_idle_drops_only_once_the_spell_is_long_enough():
    r = robot()
    tick(r, 1, n=5)
    for _ in range(5):
        r.accumulate_intent()
    tick(r, None, active=False, n=4)
    r.drop_intent_after_idle(5 * PERIOD)
    assert r.inputs["evidence_time"] > 0.0 and r.inputs["likely_goal"] == 1  # 4 idle ticks: kept
    tick(r, None, active=False)
    r.drop_intent_after_idle(5 * PERIOD)
    assert r.inputs["evidence_time"] == 0.0 and r.inputs["likely_goal"] is None
