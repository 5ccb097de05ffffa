"""Fixtures for behaviour tests: compiled behaviour charts and a fake robot (no plant).

`FakeRobot` stands in for the runtime's `RobotInterface`: it keeps the inputs dict the charts
read, records every action call, keeps |F_ref| in [F_min, F_max] like the action-force block
(a tiny force model: sampling takes the most likely level's mean, ramps move by rate x HLC
period), and owns the simulated clock. Tests script the inputs tick by tick.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from proactive_hri import statecharts
from proactive_hri.runtime.control.interface import ConflictTimer, perceived_goal, update_conflict
from proactive_hri.runtime.control.vocabulary import ROBOT_VOCABULARY

BEHAVIOURS = Path(__file__).resolve().parents[2] / "behaviours"
CHARTS = ("kcg", "follower", "hard", "soft")


class FakeRobot:
    def __init__(self, parameters: dict, n_goals: int = 3):
        p = parameters
        self.F_min, self.F_max = float(p["F_min"]), float(p["F_max"])
        self.levels = list(p["levels"])
        self.period = 1.0 / float(p["hlc_rate"])
        self.n_goals = n_goals
        self.t = 0.0
        self.on_goal = None
        self.f_ref = 0.0
        self.goal = None
        self.last_human_goal = None
        self.evidence = [0.0] * n_goals
        self.calls: list[tuple] = []
        self.inputs = {name: None for name in ROBOT_VOCABULARY.inputs}
        self.inputs.update(human_active=False, conflict=False, stretch=0.0, speed_to_goal=0.0, f_ref=0.0,
                           evidence_time=0.0, time_in_trial=0.0, conflict_for=0.0, no_conflict_for=0.0)
        self.intent = None
        self.conflict_timer = ConflictTimer(self.period)

    # ---- wiring ----
    def bindings(self) -> statecharts.Bindings:
        actions = {name: getattr(self, name) for name in ROBOT_VOCABULARY.actions}
        functions = {"at_goal": lambda g: g is not None and self.on_goal == g,
                     "at_other_goal": lambda g: self.on_goal is not None and self.on_goal != g,
                     "at_any_goal": lambda: self.on_goal is not None}
        return statecharts.Bindings(self.inputs, actions, functions, lambda: self.t)

    def level_mean(self, level: str) -> float:
        i = self.levels.index(level)
        return self.F_min + (self.F_max - self.F_min) * (i + 0.5) / len(self.levels)

    def set_inputs(self, intent=None, human_active=None, stretch=0.0, speed_to_goal=0.0):
        """What the loop does before a tick (cf. runtime RobotInterface.refresh)."""
        if human_active is None:
            human_active = intent is not None
        self.intent = intent
        if intent is not None:
            self.last_human_goal = intent
        self.inputs.update(intent=intent, human_active=human_active, stretch=stretch, speed_to_goal=speed_to_goal,
                           aimed_goal=self.goal, f_ref=self.f_ref, time_in_trial=self.t)
        update_conflict(self.inputs, self.goal, self.conflict_timer, tick=True)

    # ---- actions ----
    def _clip(self, f: float) -> float:
        return min(max(f, self.F_min), self.F_max)

    def sample_force(self, odds):
        self.calls.append(("sample_force", dict(odds)))
        self.f_ref = self._clip(self.level_mean(max(odds, key=odds.get)))
        self.inputs["f_ref"] = self.f_ref

    def set_force(self, magnitude):
        self.calls.append(("set_force", magnitude))
        self.f_ref = self._clip(magnitude)

    def ramp_force(self, rate):
        self.calls.append(("ramp_force", rate))
        self.f_ref = self._clip(self.f_ref + rate * self.period)
        self.inputs["f_ref"] = self.f_ref

    def aim(self, goal):
        self.calls.append(("aim", goal))
        assert goal is None or (isinstance(goal, int) and 0 <= goal < self.n_goals), goal
        self._aim(goal)

    def _aim(self, goal):
        """The contract: `aimed_goal` and `conflict` follow a new aim at once, within the tick."""
        self.goal = goal
        inputs = self.inputs
        inputs["aimed_goal"] = goal
        update_conflict(inputs, goal, self.conflict_timer, tick=False)

    def adopt_human_goal(self):
        self.calls.append(("adopt_human_goal",))
        self._aim(self.last_human_goal)

    def adopt_perceived_goal(self):
        self.calls.append(("adopt_perceived_goal",))
        self._aim(perceived_goal(self.evidence, self.goal, self.last_human_goal))

    def release(self):
        self.calls.append(("release",))
        self._release()

    def _release(self):
        self._aim(None)
        self.f_ref = 0.0
        self.inputs["f_ref"] = 0.0

    def accumulate_intent(self):
        self.calls.append(("accumulate_intent",))
        intent = self.inputs["intent"]
        if intent is None:
            return
        self.evidence[intent] += self.period
        self.inputs["evidence_time"] = sum(self.evidence)
        self.inputs["likely_goal"] = max(range(self.n_goals), key=lambda i: self.evidence[i])

    def reset_intent(self):
        self.calls.append(("reset_intent",))
        self.evidence = [0.0] * self.n_goals
        self.inputs.update(evidence_time=0.0, likely_goal=None)

    def abort_ramp(self):
        self.calls.append(("abort_ramp",))
        self._release()

    # ---- helpers for tests ----
    def names(self) -> list[str]:
        return [c[0] for c in self.calls]

    def last(self, name: str):
        return next(c for c in reversed(self.calls) if c[0] == name)


class Run:
    """A compiled behaviour, a fake robot and the running machine; `step()` is one HLC tick."""

    def __init__(self, chart: statecharts.Chart):
        self.chart = chart
        self.robot = FakeRobot(chart.spec.parameters)
        self.machine = chart.start(self.robot.bindings())

    def step(self, n: int = 1, **inputs):
        for _ in range(n):
            self.robot.t = round(self.robot.t + self.robot.period, 9)
            self.robot.set_inputs(**inputs)
            self.machine.tick()
        return self

    @property
    def leaf(self) -> str:
        return self.machine.leaf


_cache: dict = {}


def compiled(name: str, **overrides) -> statecharts.Chart:
    key = (name, tuple(sorted(overrides.items(), key=str)))
    if key not in _cache:
        spec = statecharts.load(BEHAVIOURS / f"{name}.yaml", overrides=overrides or None)
        _cache[key] = statecharts.compile(spec, ROBOT_VOCABULARY)
    return _cache[key]


@pytest.fixture(scope="session")
def chart():
    """chart(name, **overrides) -> the compiled behaviour (cached)."""
    return compiled


@pytest.fixture(scope="session")
def run():
    """run(name, **overrides) -> a fresh `Run` of the compiled behaviour."""
    return lambda name, **overrides: Run(compiled(name, **overrides))
