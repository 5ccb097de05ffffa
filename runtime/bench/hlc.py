"""HLC tick cost per behaviour: a tick that fires nothing, one that fires a transition, and the
hard-goal logic hand-written in plain Python as the floor (`proactive bench`)."""

from __future__ import annotations

import statistics
import time

import numpy as np

from proactive_hri import statecharts
from proactive_hri.plant.goals import GoalLayout

from ..control.action_force import ActionForce
from ..control.force_levels import ForceLevels
from ..control.interface import RobotInterface
from ..control.vocabulary import ROBOT_VOCABULARY
from ..paths import behaviours_dir

# Each bench imports what it measures when it runs: `proactive bench` loads only the figures asked for.


def _robot(p: dict, clock) -> RobotInterface:
    force = ActionForce(p["T_transient"], p["F_min"], p["F_max"], 1.0 / p["control_rate"])
    levels = ForceLevels(list(p["levels"]), p["F_min"], p["F_max"], p["level_sigma"])
    return RobotInterface(force, levels, GoalLayout(), 1.0 / p["hlc_rate"], np.random.default_rng(0), clock)


def _disagreeing(b):
    b.inputs.update(conflict=True, human_active=True, intent=2, stretch=5.0)  # no timer runs in disagreement


def _toggle_conflict(b, i):
    """The human's goal flips every 20 ticks (0.4 s): longer than switch_hold, so every flip switches."""
    flip = (i // 20) % 2
    b.inputs.update(human_active=True, intent=2 if flip else 0, stretch=5.0)
    b.owner._refresh_conflict(tick=True)


def _carrying(b):
    b.owner.on_goal = None


def _reach_goal(b, i):
    b.owner.on_goal = 0


def _perceive_then_goal(b, i):
    """perceive -> commit once the evidence is there, then commit.carry -> commit.nominal on the goal."""
    if b.inputs["evidence_time"] == 0.0:
        b.inputs.update(evidence_time=5.0, likely_goal=0, intent=0)
    else:
        b.owner.on_goal = 0


SCENARIOS = {  # behaviour: (inputs under which nothing fires, inputs under which tick i fires)
    "kcg": (_carrying, _reach_goal),
    "follower": (lambda b: None, _perceive_then_goal),
    "hard": (_disagreeing, _toggle_conflict),
    "soft": (_disagreeing, _toggle_conflict),
}


class HardByHand:
    """The hard-goal negotiation written as plain Python: the floor for a compiled chart."""

    def __init__(self, b, p: dict):
        self.i, self.a, self.clock = b.inputs, b.actions, b.clock
        self.F_abort, self.hold, self.switch_hold = p["F_abort"], p["agree_hold"], p["switch_hold"]
        self.up, self.up_max, self.v_ref, self.down = p["ramp_up"], p["ramp_up_max"], p["ramp_speed_ref"], p["ramp_down"]
        self.state, self.entered = "agreement", self.clock()
        self.a["aim"](p["robot_goal"])
        self.a["sample_force"](p["hard_odds"])

    def tick(self):
        i = self.i
        if self.state in ("agreement", "disagreement") and i["stretch"] > self.F_abort:
            self.state = "abort"
            self.a["abort_ramp"]()
            return
        if self.state == "agreement":
            if i["conflict"] and i["conflict_for"] >= self.switch_hold:
                self.state, self.entered = "disagreement", self.clock()
            elif self.clock() - self.entered >= self.hold and i["stretch"] <= self.F_abort:
                self.state = "commit"
        elif self.state == "disagreement" and not i["conflict"] and i["no_conflict_for"] >= self.switch_hold:
            self.state, self.entered = "agreement", self.clock()
        if self.state == "agreement":
            self.a["ramp_force"](-self.down)
        elif self.state == "disagreement":
            rate = self.up * (1 - i["speed_to_goal"] / self.v_ref)
            self.a["ramp_force"](min(max(rate, 0.0), self.up_max))


def _load(name: str):
    overrides = None if name == "follower" else {"robot_goal": 0}
    return statecharts.load(behaviours_dir() / f"{name}.yaml", overrides=overrides)


def hlc_figures(ticks: int = 2000) -> dict[str, tuple[float, float]]:
    """{behaviour: (no-fire us, fire us)} medians, and the hand-written hard floor."""
    out = {}
    for name, (quiet, fire) in SCENARIOS.items():
        spec = _load(name)
        chart = statecharts.compile(spec, ROBOT_VOCABULARY)

        def make_bindings(clock, p=spec.parameters):
            robot = _robot(p, clock)
            b = robot.bindings()
            b.owner = robot
            return b

        times = statecharts.bench_chart(chart, make_bindings, quiet, fire, ticks)
        if times.fired == 0:
            raise RuntimeError(f"bench {name}: no tick fired a transition")
        out[name] = (times.no_fire_us, times.fire_us)

    p = _load("hard").parameters
    now = [0.0]
    robot = _robot(p, lambda: now[0])
    b = robot.bindings()
    b.owner = robot
    hand = HardByHand(b, p)
    _disagreeing(b)
    robot._refresh_conflict(tick=True)
    hand.tick()
    no_fire = statecharts.bench_callable(hand.tick, ticks)
    fire_times = []
    for i in range(ticks):
        now[0] += 1.0 / p["hlc_rate"]
        _toggle_conflict(b, i)
        before = hand.state
        t0 = time.perf_counter()
        hand.tick()
        elapsed = time.perf_counter() - t0
        if hand.state != before:
            fire_times.append(elapsed)
    fire = statistics.median(fire_times) * 1e6
    out["hard, hand-written (floor)"] = (no_fire, fire)
    return out


def start_figures(starts: int = 50) -> dict[str, tuple[float, float, float]]:
    """{behaviour: (first start us, fresh-instance start us, reused-instance start us)}: the first
    start of a chart's shape builds its engine class; a fresh instance registers every callback;
    a reused one (released by the machine before it) is only reseated. Medians."""
    from proactive_hri.statecharts import compiler

    out = {}
    for name in SCENARIOS:
        spec = _load(name)

        def bindings(p=spec.parameters):
            return _robot(p, lambda: 0.0).bindings()

        compiler._ENGINE_CLASSES.clear()  # a new engine class, with no released instances
        chart = statecharts.compile(spec, ROBOT_VOCABULARY)
        started = time.perf_counter()
        chart.start(bindings())
        first = time.perf_counter() - started
        fresh, reused = [], []
        for _ in range(starts):
            b = bindings()
            started = time.perf_counter()
            m = chart.start(b)  # nothing released: a new instance
            fresh.append(time.perf_counter() - started)
            m.release()
            b = bindings()
            started = time.perf_counter()
            m = chart.start(b)  # the instance just released
            reused.append(time.perf_counter() - started)
        out[name] = (first * 1e6, statistics.median(fresh) * 1e6, statistics.median(reused) * 1e6)
    return out
