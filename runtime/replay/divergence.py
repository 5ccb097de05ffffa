"""Where a replay first decided otherwise than the recorded trial, and what the chart read then.

A decision is the active state after an HLC tick: the first period whose state differs is the
divergence. Everything after it is counterfactual: the recorded person's forces are held fixed,
but that person would have reacted to a robot that decided otherwise.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..control.recorder import COLUMNS, goal_name


@dataclass
class Divergence:
    period: int
    t: float  # s on the loop's clock
    recorded_state: str | None  # None: the recording had ended
    replayed_state: str | None  # None: the replay had ended
    inputs: dict  # what the replay's chart read at that period
    on: str = "state"  # what differs first: the state, or (another chart's) F_ref, or where the trial ended

    def to_dict(self, start: float) -> dict:
        return {"period": self.period, "t_s": round(self.t - start, 4), "on": self.on,
                "recorded_state": self.recorded_state, "replayed_state": self.replayed_state, "inputs": self.inputs}

    @property
    def where(self) -> str:
        """recorded -> replayed, as a table shows where trials diverged."""
        if self.on == "F_ref" and self.recorded_state == self.replayed_state:
            return f"{self.recorded_state}: F_ref"
        return f"{self.recorded_state or '(ended)'} -> {self.replayed_state or '(ended)'}"


def _row_inputs(row, idle_force: float, layout) -> dict:
    at = {name: row[COLUMNS.index(name)] for name in COLUMNS}
    stretch = math.hypot(at["Fstr_x"], at["Fstr_y"])
    human = math.hypot(at["FH_x"], at["FH_y"])
    on = layout.at_goal(at["x"], at["y"])
    return {"stretch_N": round(stretch, 4), "intent": goal_name(int(at["intent"])),
            "human_force_N": round(human, 4), "human_active": bool(human >= idle_force),
            "f_ref_N": round(math.hypot(at["Fref_x"], at["Fref_y"]), 4),
            "tray": [round(at["x"], 4), round(at["y"], 4), round(at["yaw"], 4)],
            "on_goal": None if on is None else f"g{on + 1}"}


def first_divergence(recorded_states: list, replayed_states: list, rows, dt: float, idle_force: float,
                     layout, decisions: tuple | None = None) -> Divergence | None:
    """The first period whose active state differs (or, given `decisions` (recorded, replayed), whose
    decision differs), or where one of the two had ended."""
    a, b = decisions if decisions is not None else (recorded_states, replayed_states)
    n = min(len(a), len(b))
    k = next((i for i in range(n) if a[i] != b[i]), None)
    if k is None:
        if len(a) == len(b):
            return None
        k = n
    row = rows[min(k, len(rows) - 1)]  # the inputs of period k are made before its HLC tick
    inputs = _row_inputs(row, idle_force, layout)
    if k > 0:  # F_ref as the tick found it, before it decided
        before = rows[min(k, len(rows)) - 1]
        inputs["f_ref_N"] = round(math.hypot(before[COLUMNS.index("Fref_x")], before[COLUMNS.index("Fref_y")]), 4)
    ours = recorded_states[k] if k < len(recorded_states) else None
    theirs = replayed_states[k] if k < len(replayed_states) else None
    on = "state" if ours != theirs or decisions is None else "F_ref"
    if k >= min(len(recorded_states), len(replayed_states)):
        on = "end"
    return Divergence(k, k * dt, ours, theirs, inputs, on)


def first_difference(recorded: np.ndarray | None, replayed: np.ndarray) -> int | None:
    """The first period at which two per-period series differ (bit for bit, NaN equal to NaN), or
    where the shorter ends; None if they are equal throughout."""
    if recorded is None:
        return None
    n = min(len(recorded), len(replayed))
    a, b = np.asarray(recorded[:n], float), np.asarray(replayed[:n], float)
    same = (a == b) | (np.isnan(a) & np.isnan(b))
    if same.ndim > 1:
        same = same.all(axis=1)
    bad = np.flatnonzero(~same)
    if len(bad):
        return int(bad[0])
    return None if len(recorded) == len(replayed) else n


def periods_of(transitions, control_rate: float) -> list[tuple[int, str, str]]:
    """Transitions (t, source, target) with their times as period numbers."""
    return [(int(round(t * control_rate)), a, b) for t, a, b in transitions]
