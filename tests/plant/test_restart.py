"""A hard human who stops and restarts in a standoff (plant/humans/restart.py), against a robot that pushes
elsewhere; where it does not restart, the trial is the same bits as without the option."""

from __future__ import annotations

import pytest

from proactive_hri.plant.humans import HumanPartner
from proactive_hri.plant.humans.batch import batchable

from .test_humans import names, population, simulate, typical  # noqa: F401 - the harness and its fixture


def _events(human, name):
    return [t for t, event, _ in human.events if event == name]


def test_in_a_standoff_a_restarting_hard_human_pauses_then_leads_again(population):
    params = typical(population, restart_prob=1.0, restart_after=1.5, restart_pause=0.8)
    human = HumanPartner(params, "hard", 0)
    human.restarts = True
    simulate(human, duration=12.0, robot_goal=2, robot_force=40.0, stop_at_goal=False)
    decided, paused = _events(human, "decide_pause")[0], _events(human, "pause")[0]
    assert paused == pytest.approx(decided + params.reaction_time, abs=0.011)  # a decision acts a reaction time later
    assert decided >= params.grasp_reaction + params.onset_delay + params.restart_after  # resisted that long, at least
    restarted = [t for t in _events(human, "lead") if t > paused]
    assert restarted and restarted[0] == pytest.approx(paused + params.restart_pause, abs=0.011)
    assert len(_events(human, "pause")) == 1  # once per trial
    assert not batchable(human)  # it acts alone, not in the arrays


@pytest.mark.parametrize("commitment, prob", [("hard", 0.0), ("soft", 1.0), ("none", 1.0)])
def test_where_no_one_restarts_the_option_changes_no_bit(population, commitment, prob):
    goal = None if commitment == "none" else 0
    runs = []
    for restarts in (False, True):
        human = HumanPartner(typical(population, restart_prob=prob, restart_after=1.0), commitment, goal)
        human.restarts = restarts
        runs.append((*simulate(human, duration=8.0, robot_goal=2, robot_force=30.0, stop_at_goal=False), human.events))
        assert "pause" not in names(human)
    assert runs[0] == runs[1]
