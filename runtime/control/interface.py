"""The robot side of the vocabulary: the actions a behaviour calls and the inputs it reads.

One `RobotInterface` per trial. The loop calls `refresh` before every HLC tick; the compiled
machine calls the actions through `bindings()`. Every draw comes from the trial's seeded
generator.
"""

from __future__ import annotations

from proactive_hri.plant.kernel import FLOATS, driver, law
from proactive_hri.statecharts.vocabulary import Bindings

from ..intent.recognizer import likeliest
from .action_force import ActionForce
from .force_levels import ForceLevels


class ConflictTimer:
    """How long `conflict` has kept its value (`held`, s, counted in HLC ticks of `period`): the
    timer thresholds that keep one misread sample from switching the negotiation (`conflict_for`,
    `no_conflict_for`); `update_conflict` keeps it."""

    __slots__ = ("period", "held")

    def __init__(self, period: float):
        self.period = period
        self.held = 0.0


@law
def conflicting(active, intent, goal):
    """`conflict`: the human is active and its recognised goal is not the aimed one (-1: none, either)."""
    return active & (intent >= 0) & (goal >= 0) & (intent != goal)


@law
def held_for(conflict, was, held, period, ops):
    """How long `conflict` has kept its value, after a tick of `period` (0 for a change within a
    tick): from 0 at a change, a period more without one; with `conflict_for` and `no_conflict_for`."""
    changed = conflict != was
    longer = held + period
    held = ops.where(changed, 0.0, longer)
    return held, ops.where(conflict, held, 0.0), ops.where(conflict, 0.0, held)


@law
def idle_for(active, idle, period, ops):
    """How long the human has been idle after a tick of `period` (0 while active)."""
    longer = idle + period
    return ops.where(active, 0.0, longer)


@law
def along(vx, vy, ux, uy):
    """`speed_to_goal`: the tray's velocity along the unit vector (ux, uy) toward the aimed goal."""
    return vx * ux + vy * uy


@law
def ramped(magnitude, rate, period, f_min, f_max, ops):
    """`ramp_force(rate)`: |F_ref| after a tick of `period` at `rate` N/s, as `min(max(m, F_min), F_max)`
    (a ramp never releases)."""
    m = magnitude + rate * period
    low = ops.larger(m, f_min)
    return ops.smaller(low, f_max)


@law
def tally(evidence, ops):
    """The evidence per goal's total (summed left to right, as `sum`) and its likeliest goal (the
    first of equals, as `max`): over one trial's list, or over the rows of (goals, trials) arrays."""
    total = 0.0
    for e in evidence:
        total = total + e
    return total, likeliest(evidence, ops)


@law
def drop_due(idle, gap, evidence_time):
    """`drop_intent_after_idle(gap)` drops the evidence: an idle spell of `gap` s at least, and evidence to drop."""
    return (idle >= gap) & (evidence_time > 0.0)


def update_conflict(inputs: dict, goal, timer: ConflictTimer, tick: bool) -> None:
    """Set `conflict` and its timers (the laws above) in `inputs`: a change starts the count at 0; a
    tick (`tick`) without one adds a period."""
    intent = inputs["intent"]
    conflict = conflicting.floats(inputs["human_active"], -1 if intent is None else intent, -1 if goal is None else goal)
    held, conflict_for, no_conflict_for = held_for.floats(conflict, inputs["conflict"], timer.held,
                                                          timer.period if tick else 0.0, FLOATS)
    timer.held = held
    inputs["conflict"], inputs["conflict_for"], inputs["no_conflict_for"] = conflict, conflict_for, no_conflict_for


def perceived_goal(evidence: list[float], aimed, last_reading):
    """The goal the accumulated readings voted for most, the aimed goal excluded (the readings that
    made the conflict); the last reading when no other goal has a vote. Ties go to the lower goal."""
    votes = [(seconds, -g) for g, seconds in enumerate(evidence) if g != aimed and seconds > 0]
    return -max(votes)[1] if votes else last_reading


class RobotInterface:
    def __init__(self, force: ActionForce, levels: ForceLevels, layout, hlc_period: float, rng, clock):
        self.force = force
        self.levels = levels
        self.layout = layout
        self.hlc_period = hlc_period
        self.rng = rng
        self.clock = clock
        self.n_goals = len(layout.positions)
        self.on_goal: int | None = None
        self.evidence = [0.0] * self.n_goals
        self.last_human_goal: int | None = None
        self.aborted = False
        self._conflict_timer = ConflictTimer(hlc_period)
        self.events: list[tuple[float, str, str]] = []
        self.inputs = {
            "intent": None,
            "human_active": False,
            "conflict": False,
            "conflict_for": 0.0,
            "no_conflict_for": 0.0,
            "stretch": 0.0,
            "speed_to_goal": 0.0,
            "aimed_goal": None,
            "f_ref": 0.0,
            "likely_goal": None,
            "evidence_time": 0.0,
            "idle_for": 0.0,
            "time_in_trial": 0.0,
        }

    def bindings(self) -> Bindings:
        actions = {
            "sample_force": self.sample_force,
            "set_force": self.set_force,
            "ramp_force": self.ramp_force,
            "aim": self.aim,
            "adopt_human_goal": self.adopt_human_goal,
            "adopt_perceived_goal": self.adopt_perceived_goal,
            "release": self.release,
            "accumulate_intent": self.accumulate_intent,
            "reset_intent": self.reset_intent,
            "drop_intent_after_idle": self.drop_intent_after_idle,
            "abort_ramp": self.abort_ramp,
        }
        functions = {"at_goal": self.at_goal, "at_other_goal": self.at_other_goal, "at_any_goal": self.at_any_goal}
        return Bindings(inputs=self.inputs, actions=actions, functions=functions, clock=self.clock)

    # ---- inputs ----
    @driver
    def speed_to_goal(self, x: float, y: float, vx: float, vy: float) -> float:
        """The tray's speed toward the aimed goal, m/s (0 without one)."""
        goal = self.force.goal
        if goal is None:
            return 0.0
        ux, uy = self.layout.direction(goal, x, y)
        return along(vx, vy, ux, uy)

    @driver
    def refresh(self, t: float, speed_to_goal: float, intent, human_active: bool, stretch: float):
        """The inputs of the tick about to run: `speed_to_goal` as `speed_to_goal()` gives it (the
        lock-step engine computes it for all its trials at once)."""
        inputs, force = self.inputs, self.force
        if intent is not None:
            self.last_human_goal = intent
        goal = force.goal
        inputs["intent"] = intent
        inputs["human_active"] = human_active
        inputs["idle_for"] = idle_for.floats(human_active, inputs["idle_for"], self.hlc_period, FLOATS)
        update_conflict(inputs, goal, self._conflict_timer, True)
        inputs["stretch"] = stretch
        inputs["speed_to_goal"] = speed_to_goal
        inputs["aimed_goal"] = goal
        inputs["f_ref"] = force.magnitude
        inputs["time_in_trial"] = t

    def _refresh_conflict(self, tick: bool = False) -> None:
        """`conflict` follows the aimed goal at once, so guards later in the same tick see the new aim."""
        update_conflict(self.inputs, self.force.goal, self._conflict_timer, tick)

    # ---- functions ----
    def at_goal(self, goal) -> bool:
        return goal is not None and self.on_goal == goal

    def at_other_goal(self, goal) -> bool:
        return self.on_goal is not None and self.on_goal != goal

    def at_any_goal(self) -> bool:
        return self.on_goal is not None

    # ---- actions ----
    def sample_force(self, odds) -> None:
        level, magnitude = self.levels.sample(odds, self.rng)
        self.force.set_magnitude(magnitude)
        self._log("sample_force", f"{level} {self.force.magnitude:.2f} N")
        self.inputs["f_ref"] = self.force.magnitude

    def set_force(self, magnitude) -> None:
        self.force.set_magnitude(float(magnitude))
        self.inputs["f_ref"] = self.force.magnitude

    def ramp_force(self, rate) -> None:
        force = self.force
        force.magnitude = ramped.floats(force.magnitude, float(rate), self.hlc_period, force.F_min, force.F_max, FLOATS)
        self.inputs["f_ref"] = force.magnitude

    def aim(self, goal) -> None:
        if goal is not None and not (isinstance(goal, int) and 0 <= goal < self.n_goals):
            raise ValueError(f"aim: {goal!r} is not a goal of the layout")
        self.force.aim(goal)
        self.inputs["aimed_goal"] = goal
        self._refresh_conflict()
        self._log("aim", "none" if goal is None else f"g{goal + 1}")

    def adopt_human_goal(self) -> None:
        self.aim(self.last_human_goal)

    def adopt_perceived_goal(self) -> None:
        self.aim(perceived_goal(self.evidence, self.force.goal, self.last_human_goal))

    def release(self) -> None:
        self.force.release()
        self.inputs["aimed_goal"] = None
        self.inputs["f_ref"] = 0.0
        self._refresh_conflict()

    def accumulate_intent(self) -> None:
        intent = self.inputs["intent"]
        if intent is None:
            return
        self.evidence[intent] += self.hlc_period
        self.inputs["evidence_time"], self.inputs["likely_goal"] = tally.floats(self.evidence, FLOATS)

    def drop_intent_after_idle(self, gap) -> None:
        """Readings an idle spell of `gap` s separates from the present belong to an earlier action
        (a holding hand's load before the move): drop them, once the spell is that long."""
        if drop_due.floats(self.inputs["idle_for"], float(gap), self.inputs["evidence_time"]):
            self.reset_intent()
            self._log("drop_intent", f"idle {self.inputs['idle_for']:.2f} s")

    def reset_intent(self) -> None:
        self.evidence = [0.0] * self.n_goals
        self.inputs["evidence_time"] = 0.0
        self.inputs["likely_goal"] = None

    def abort_ramp(self) -> None:
        self.release()
        self.aborted = True
        self._log("abort_ramp", "stretch force")

    # ---- the protocol's beeps, in the trial's log ----
    def log_grasp(self, t: float) -> None:
        self.events.append((t, "grasp detected", "beep 2: the trial starts"))

    def log_goal_reached(self, t: float, goal: int) -> None:
        self.events.append((t, "goal reached", f"beep 3: g{goal + 1}"))

    def _log(self, name: str, detail: str) -> None:
        self.events.append((self.clock(), name, detail))
