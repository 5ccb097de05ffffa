"""Which recorded streams a chart's decisions rest on, so a recording that lacks one is refused
before the replay, naming the chart's line that reads it.

The loop makes every input of the robot vocabulary from the plant's sample; this table says from
which parts of it. The human's wrench is read by every chart (the grasp starts the trial), the
pose by every chart too (F_ref points from it; the goal sites end a trial).
"""

from __future__ import annotations

import ast

from .recorded import STREAMS

_INTENT = ("human_wrench", "robot_wrench", "pose", "twist")  # the recogniser's features: force, power, velocity, stretch
NEEDS = {
    "intent": _INTENT, "conflict": _INTENT, "conflict_for": _INTENT, "no_conflict_for": _INTENT,
    "likely_goal": _INTENT, "evidence_time": _INTENT,
    "accumulate_intent": _INTENT, "adopt_human_goal": _INTENT, "adopt_perceived_goal": _INTENT,
    "drop_intent_after_idle": ("human_wrench",),
    "human_active": ("human_wrench",), "idle_for": ("human_wrench",),
    "stretch": ("human_wrench", "robot_wrench", "pose"),
    "speed_to_goal": ("pose", "twist"),
    "at_goal": ("pose",), "at_other_goal": ("pose",), "at_any_goal": ("pose",),
}
ALWAYS = ("human_wrench", "pose")


def _names(expr) -> set[str]:
    if expr is None:
        return set()
    return {n.id for n in ast.walk(expr.tree) if isinstance(n, ast.Name)}


def reads(spec) -> list[tuple[str, object]]:
    """(input or action name, where it is written) of every vocabulary name the chart and its
    included charts use, in the order written."""
    out, specs = [], [spec]
    while specs:
        chart = specs.pop(0)
        states = list(chart.states.values())
        while states:
            state = states.pop(0)
            states[:0] = list(state.states.values())
            for call in (*state.enter, *state.during, *state.exit):
                out.append((call.name, call.where))
                for arg in call.args:
                    out += [(n, arg.where) for n in sorted(_names(arg))]
            for t in state.transitions:
                for expr in (t.when, t.after):
                    if expr is not None:
                        out += [(n, expr.where) for n in sorted(_names(expr))]
            if state.include is not None:
                out += [(n, e.where) for e in state.include.bindings.values() for n in sorted(_names(e))]
                specs.append(state.include.spec)
    return [(name, where) for name, where in out if name in NEEDS]


def unsupplied(spec, missing: list[str]) -> str | None:
    """What the chart reads that the absent streams would have made, as one line; None if nothing."""
    if not missing:
        return None
    for stream in ALWAYS:
        if stream in missing:
            return (f"the recording holds no {STREAMS[stream][1]} ({STREAMS[stream][0]} in a proactive recording), "
                    "which every chart reads (the grasp, the filters, the goal sites, F_ref's direction)")
    for name, where in reads(spec):
        lacking = [s for s in NEEDS[name] if s in missing]
        if lacking:
            return (f"chart {spec.name} reads `{name}` ({where}), which needs {STREAMS[lacking[0]][1]}; "
                    "the recording has none")
    return None
