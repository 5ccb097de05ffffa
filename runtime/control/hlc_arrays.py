"""The HLC ticks that fire nothing, for many trials at once: the robot vocabulary's side of
`statecharts.arrays`.

At an HLC tick the lock-step engine asks each chart's `ArrayPlan` which machines have a true
guard. Those tick in plain Python, as alone (`Machine.tick`); the others only run their
states' `during` actions, here, as arrays: `ramp_force`, `accumulate_intent`, `reset_intent` and
`drop_intent_after_idle` as `RobotInterface` runs them, on the engine's copies of |F_ref| and of
the perception block's evidence. A drop that would happen (it writes to the trial's log) leaves
its trial to its own tick, as does a state with any other `during` action.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from proactive_hri.statecharts.arrays import ArrayPlan, Values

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
            if name == "ramp_force":  # RobotInterface.ramp_force: min(max(m, F_min), F_max)
                rate = np.asarray(plan.evaluate(args[0], values), dtype=float)
                m = state.magnitude + rate * period
                m = np.where(f_min > m, f_min, m)
                m = np.where(f_max < m, f_max, m)
                state.magnitude = np.where(here, m, state.magnitude)
                values.inputs["f_ref"] = state.magnitude
            elif name == "accumulate_intent":
                seen = here & (intent >= 0)
                if np.count_nonzero(seen):
                    rows = np.flatnonzero(seen)
                    state.evidence[intent[rows], rows] += period[rows]
                    total = 0.0
                    for e in state.evidence:  # sum(evidence), left to right
                        total = total + e
                    state.evidence_time = np.where(seen, total, state.evidence_time)
                    state.likely_goal = np.where(seen, np.argmax(state.evidence, axis=0), state.likely_goal)
            elif name == "reset_intent":
                _reset(state, here)
            else:  # drop_intent_after_idle(gap): once due, the trial's own tick drops and logs it
                gap = np.asarray(plan.evaluate(args[0], values), dtype=float)
                alone |= here & (values.inputs["idle_for"] >= gap) & (state.evidence_time > 0.0)
            values.inputs["evidence_time"], values.inputs["likely_goal"] = state.evidence_time, state.likely_goal
    return alone


def _reset(state: Perception, here: np.ndarray) -> None:
    state.evidence = np.where(here, 0.0, state.evidence)
    state.evidence_time = np.where(here, 0.0, state.evidence_time)
    state.likely_goal = np.where(here, -1, state.likely_goal)
