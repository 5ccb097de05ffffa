"""The HLC ticks that fire nothing, for many trials at once: the robot vocabulary's side of
`statecharts.arrays`.

At an HLC tick the lock-step engine asks each chart's `ArrayPlan` which machines have a true
guard. Those tick in plain Python, as alone (`Machine.tick`); the others only run their
states' `during` actions, here, as arrays: `ramp_force`, `accumulate_intent`, `reset_intent` and
`drop_intent_after_idle` by the laws `RobotInterface` runs them by (interface.py: `ramped`, `tally`,
`drop_due`), on the engine's copies of |F_ref| and of the perception block's evidence. A drop that would happen (it writes to the trial's log) leaves
its trial to its own tick, as does a state with any other `during` action.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from proactive_hri.plant.kernel import ARRAYS
from proactive_hri.statecharts.arrays import ArrayPlan, Values

from .interface import drop_due, ramped, tally

DURINGS = ("ramp_force", "accumulate_intent", "reset_intent", "drop_intent_after_idle")
FUNCTIONS = ("at_goal", "at_other_goal", "at_any_goal")
INPUTS = ("intent", "human_active", "conflict", "conflict_for", "no_conflict_for", "stretch", "speed_to_goal",
          "aimed_goal", "f_ref", "likely_goal", "evidence_time", "idle_for", "time_in_trial")


def usable(plan: ArrayPlan) -> bool:
    """Whether the engine can run `plan`'s machines' quiet ticks as arrays (it reads only the robot
    vocabulary's inputs and queries, and runs only the durings here)."""
    return (plan.inputs <= set(INPUTS) and plan.functions <= set(FUNCTIONS)
            and plan.actions <= set(DURINGS))


def functions(on_goal: np.ndarray) -> dict:
    """The vocabulary's queries over the trials (`RobotInterface.at_goal` ...), -1: no goal."""
    return {
        "at_goal": lambda goal: (goal >= 0) & (on_goal == goal),
        "at_other_goal": lambda goal: (on_goal >= 0) & (on_goal != goal),
        "at_any_goal": lambda: on_goal >= 0,
    }


@dataclass
class Perception:
    """What a quiet tick's durings change, copied: |F_ref|, the evidence per goal (G, n), its sum
    and its likeliest goal (-1: none)."""

    magnitude: np.ndarray
    evidence: np.ndarray
    evidence_time: np.ndarray
    likely_goal: np.ndarray


def run_durings(plan: ArrayPlan, leaf: np.ndarray, lanes: np.ndarray, values: Values, state: Perception,
                intent: np.ndarray, period: np.ndarray, f_min: np.ndarray, f_max: np.ndarray) -> np.ndarray:
    """The durings of the machines where `lanes` (at `leaf`), in `state`; returns where a machine
    must tick alone instead (a drop of its evidence is due)."""
    alone = np.zeros(len(lanes), dtype=bool)
    for node, durings in plan.node_durings:
        here = plan.in_state(node, leaf) & lanes
        if not np.count_nonzero(here):
            continue
        for name, args in durings:
            if name == "ramp_force":
                rate = np.asarray(plan.evaluate(args[0], values), dtype=float)
                state.magnitude = np.where(here, ramped(state.magnitude, rate, period, f_min, f_max, ARRAYS),
                                           state.magnitude)
                values.inputs["f_ref"] = state.magnitude
            elif name == "accumulate_intent":
                seen = here & (intent >= 0)
                if np.count_nonzero(seen):
                    rows = np.flatnonzero(seen)
                    state.evidence[intent[rows], rows] += period[rows]
                    total, likely = tally(state.evidence, ARRAYS)
                    state.evidence_time = np.where(seen, total, state.evidence_time)
                    state.likely_goal = np.where(seen, likely, state.likely_goal)
            elif name == "reset_intent":
                _reset(state, here)
            else:  # drop_intent_after_idle(gap): once due, the trial's own tick drops and logs it
                gap = np.asarray(plan.evaluate(args[0], values), dtype=float)
                alone |= here & drop_due(values.inputs["idle_for"], gap, state.evidence_time)
            values.inputs["evidence_time"], values.inputs["likely_goal"] = state.evidence_time, state.likely_goal
    return alone


def _reset(state: Perception, here: np.ndarray) -> None:
    state.evidence = np.where(here, 0.0, state.evidence)
    state.evidence_time = np.where(here, 0.0, state.evidence_time)
    state.likely_goal = np.where(here, -1, state.likely_goal)
